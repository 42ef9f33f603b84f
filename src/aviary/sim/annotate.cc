#include "aviary/sim/annotate.h"

#include <algorithm>

namespace aviary {

std::vector<WildSequence> DeriveWildSequences(const std::vector<FramePoses>& poses,
                                              const std::vector<TruePeriod>& periods,
                                              int segment) {
  std::vector<WildSequence> sequences;
  for (const TruePeriod& p : periods) {
    if (!p.stationary && p.truncated) continue;
    WildSequence s;
    s.kind = p.stationary ? SequenceKind::kStationary : SequenceKind::kMotion;
    s.bird = p.bird;
    s.segment = segment;
    s.start_frame = p.start;
    s.end_frame = p.end;
    const BirdPose& a = poses[p.start.value()][p.bird.value()];
    const BirdPose& b = poses[p.end.value()][p.bird.value()];
    s.start_head = a.head;
    s.start_tail = a.tail;
    s.end_head = b.head;
    s.end_tail = b.tail;
    sequences.push_back(s);
  }
  std::stable_sort(sequences.begin(), sequences.end(), [](const auto& x, const auto& y) {
    if (x.start_frame != y.start_frame) return x.start_frame < y.start_frame;
    if (x.bird != y.bird) return x.bird < y.bird;
    return x.kind < y.kind;
  });
  for (std::size_t i = 0; i < sequences.size(); ++i) sequences[i].seq_id = static_cast<long>(i);
  return sequences;
}

std::vector<WildSong> DeriveSongs(const std::vector<FramePoses>& poses) {
  std::vector<WildSong> songs;
  for (std::size_t f = 0; f < poses.size(); ++f) {
    for (std::size_t b = 0; b < poses[f].size(); ++b) {
      if (poses[f][b].singing) {
        songs.push_back({bird_t(static_cast<long>(b)), frame_t(static_cast<long>(f))});
      }
    }
  }
  return songs;
}

}  // namespace aviary
