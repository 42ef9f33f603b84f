// The social analysis run on the simulator's annotations recovers the social structure the
// behaviour model followed (issue 6): every true pair bond and no false one, and the
// David's-score order of the males with Kendall tau >= 0.8 with the true order, on 15
// simulated minutes of each of three seeds.
#include <algorithm>

#include <gtest/gtest.h>

#include "aviary/sim/annotate.h"
#include "aviary/sim/behaviour.h"
#include "aviary/social/from_sequences.h"
#include "aviary/social/tracks_input.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

double KendallTau(const std::vector<long>& a, const std::vector<long>& b) {
  // Both are orders of the same items; tau = (concordant - discordant) / pairs.
  auto position = [](const std::vector<long>& order, long item) {
    return std::find(order.begin(), order.end(), item) - order.begin();
  };
  long concordant = 0, discordant = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = i + 1; j < a.size(); ++j) {
      const bool same = (position(b, a[i]) < position(b, a[j]));
      (same ? concordant : discordant)++;
    }
  }
  return static_cast<double>(concordant - discordant) / (concordant + discordant);
}

TEST(SocialTruth, FifteenMinutesRecoverBondsAndDominance) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const AviaryScene scene = MakeReferenceAviary();
    const auto flock = MakeFlock(15, 6, seed);
    constexpr double kFps = 40;
    const long frames = 900 * 40;
    const BehaviourTruth truth = SimulateBehaviour(scene, flock, BehaviourOptions{}, frames, kFps, seed);
    const auto sequences = DeriveWildSequences(truth.poses, truth.periods);
    SocialInput in;
    in.fps = kFps;
    in.last_frame = frames - 1;
    for (const auto& b : flock) in.birds.push_back({b.id, b.name(), b.sex});
    in.periods = PeriodsFromSequences(
        sequences, [](const WildSequence& s) { return s.kind == SequenceKind::kStationary; },
        [](const WildSequence& s) { return "sim seq_id " + std::to_string(s.seq_id); });
    for (const auto& s : DeriveSongs(truth.poses)) in.songs.push_back({s.bird, s.frame, "sim"});
    const SocialOptions options;
    const InteractionSet set = DetectInteractions(in, options);
    const auto bonds = FindPairBonds(in, set, options);
    std::vector<std::pair<long, long>> found, expected;
    for (const auto& b : bonds) {
      found.emplace_back(b.female.value(), b.male.value());
      std::printf("  bond %ld-%ld share %.2f songs %ld of %ld\n", b.female.value(), b.male.value(),
                  b.share, b.songs, b.total);
    }
    for (const auto& [f, m] : truth.social.pair_bonds) expected.emplace_back(f.value(), m.value());
    std::sort(found.begin(), found.end());
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(found, expected) << "seed " << seed;

    const auto rows = Dominance(in, set, options);
    std::vector<std::pair<double, long>> males;
    for (const auto& r : rows) {
      if (flock[r.bird.value()].sex == Sex::kMale) males.emplace_back(-r.davids_score, r.bird.value());
    }
    std::sort(males.begin(), males.end());
    std::vector<long> by_score, true_order;
    for (const auto& [score, id] : males) by_score.push_back(id);
    for (auto m : truth.social.dominance) true_order.push_back(m.value());
    const double tau = KendallTau(by_score, true_order);
    std::printf("seed %d: %zu bonds found (%zu true), %zu displacements, tau %.3f\n",
                static_cast<int>(seed), found.size(), expected.size(), set.displacements.size(),
                tau);
    EXPECT_GE(tau, 0.8) << "seed " << seed;
  }
}

// Identity-labelled tracks (here: the truth's body centres, as a perfect tracker with
// identities would give) yield the stationary periods the annotations have.
TEST(SocialTruth, StationaryPeriodsFromTracksMatchTheAnnotations) {
  testing::TempDir dir;
  const AviaryScene scene = MakeReferenceAviary();
  const auto flock = MakeFlock(15, 6, 4);
  constexpr double kFps = 40;
  const BehaviourTruth truth = SimulateBehaviour(scene, flock, BehaviourOptions{}, 300 * 40, kFps, 4);
  std::string csv = "frame,time,track_id,x,y,z,bird_id\n";
  for (std::size_t f = 0; f < truth.poses.size(); ++f) {
    for (std::size_t b = 0; b < flock.size(); ++b) {
      const Eigen::Vector3d c = (truth.poses[f][b].head + truth.poses[f][b].tail) / 2;
      csv += fmt::format("{},{},{},{},{},{},{}\n", f, f / kFps, b, c.x(), c.y(), c.z(), b);
    }
  }
  WriteFileAtomically(dir / "tracks.csv", csv);
  const auto periods = StationaryPeriodsFromTracks(dir / "tracks.csv", kFps, TrackStationaryOptions{});
  const auto sequences = DeriveWildSequences(truth.poses, truth.periods);
  int long_ones = 0, matched = 0;
  for (const auto& s : sequences) {
    if (s.kind != SequenceKind::kStationary || s.length() < 3 * kFps) continue;
    ++long_ones;
    for (const auto& p : periods) {
      if (p.bird != s.bird) continue;
      const long overlap = std::min(p.end.value(), s.end_frame.value()) -
                           std::max(p.start.value(), s.start_frame.value()) + 1;
      if (overlap >= 0.8 * s.length()) {
        ++matched;
        break;
      }
    }
  }
  std::printf("%d of %d stationary sequences over 3 s matched by a track period\n", matched, long_ones);
  ASSERT_GT(long_ones, 40);
  // (59 of 59 at the time of writing; a hop along the perch could split a period.)
  EXPECT_GE(matched, 0.95 * long_ones) << matched << " of " << long_ones;
}

}  // namespace
}  // namespace aviary
