#include "aviary/pipeline/wild_benchmark.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "aviary/track/oracle.h"
#include "aviary/track/tracks_io.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

// The truth's rows by frame: rows_[offsets_[f] .. offsets_[f + 1]) are frame f's birds.
class TruthIndex {
 public:
  explicit TruthIndex(const MotSequence& truth) : truth_(truth) {
    long frames = truth.detections.empty() ? 0 : truth.detections.back().frame.value() + 1;
    offsets_.assign(frames + 1, 0);
    for (const auto& d : truth.detections) ++offsets_[d.frame.value() + 1];
    for (long f = 0; f < frames; ++f) offsets_[f + 1] += offsets_[f];
  }
  // Every bird's body centre at `frame` (empty outside the truth).
  std::vector<std::pair<long, Eigen::Vector3d>> At(frame_t frame) const {
    std::vector<std::pair<long, Eigen::Vector3d>> out;
    const long f = frame.value();
    if (f < 0 || f + 1 >= static_cast<long>(offsets_.size())) return out;
    for (long i = offsets_[f]; i < offsets_[f + 1]; ++i) {
      out.emplace_back(truth_.detections[i].id.value(), truth_.detections[i].position_in_world);
    }
    return out;
  }

 private:
  const MotSequence& truth_;
  std::vector<long> offsets_;
};

// Nearest bird to `p` among `birds`, other than `exclude` (or any when exclude < 0).
double NearestOther(const std::vector<std::pair<long, Eigen::Vector3d>>& birds,
                    const Eigen::Vector3d& p, long exclude) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [id, q] : birds) {
    if (id != exclude) best = std::min(best, (q - p).norm());
  }
  return best;
}

double DistanceTo(const std::vector<std::pair<long, Eigen::Vector3d>>& birds,
                  const Eigen::Vector3d& p, long id) {
  for (const auto& [b, q] : birds) {
    if (b == id) return (q - p).norm();
  }
  return std::numeric_limits<double>::infinity();
}

WildFailure Classify(const WildSequence& seq, const Track& hyp, const TruthIndex& truth,
                     const WildBenchmarkOptions& options, double start_distance) {
  if (start_distance > options.match_distance) return WildFailure::kMissedAtStart;
  const long target = seq.bird.value();
  const frame_t last = std::min(seq.end_frame, hyp.last_frame());
  const TrackPoint* end_point = hyp.At(last);
  AVIARY_CHECK(end_point != nullptr);
  const auto birds = truth.At(last);
  const double to_target = DistanceTo(birds, end_point->position, target);
  const double to_other = NearestOther(birds, end_point->position, target);
  if (to_target <= options.match_distance && last < seq.end_frame) return WildFailure::kLost;
  if (to_other <= options.match_distance) {
    // A merge: at some frame both the target and another bird lay within match_distance of
    // the hypothesis (one cloud for two birds), before it ended on the other bird.
    for (frame_t f = seq.start_frame; f <= last; ++f) {
      const TrackPoint* p = hyp.At(f);
      if (p == nullptr) continue;
      const auto at = truth.At(f);
      if (DistanceTo(at, p->position, target) <= options.match_distance &&
          NearestOther(at, p->position, target) <= options.match_distance) {
        return WildFailure::kMergedClouds;
      }
    }
    return WildFailure::kIdentitySwitch;
  }
  if (std::min(to_target, to_other) > 2 * options.match_distance) return WildFailure::kGhost;
  return WildFailure::kOther;
}

}  // namespace

const char* ToString(WildFailure failure) {
  switch (failure) {
    case WildFailure::kNone: return "none";
    case WildFailure::kNoHypothesis: return "no hypothesis at the first frame";
    case WildFailure::kMissedAtStart: return "target missed at the first frame";
    case WildFailure::kIdentitySwitch: return "identity switch";
    case WildFailure::kMergedClouds: return "merged clouds, then a switch";
    case WildFailure::kGhost: return "ghost (ends near no bird)";
    case WildFailure::kLost: return "lost (track ends early on the target)";
    case WildFailure::kOther: return "other";
  }
  return "?";
}

WildBenchmarkResult RunWildBenchmark(const WildDataset& dataset,
                                     const std::vector<CandidateFrame>& candidates,
                                     const WildBenchmarkOptions& options,
                                     const MotSequence* truth) {
  options.tracker.Check();
  options.departures.Check();
  options.rests.Check();
  options.twins.Check();
  options.ends.Check();
  if (candidates.empty()) ThrowInput("wild benchmark: no candidate frames");
  const long base = candidates.front().frame.value();
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    AVIARY_CHECK(candidates[i].frame.value() == base + static_cast<long>(i));
  }
  const long last_covered = base + static_cast<long>(candidates.size()) - 1;
  std::optional<TruthIndex> index;
  if (truth != nullptr) index.emplace(*truth);

  WildBenchmarkResult result;
  result.analysed = truth != nullptr;
  std::vector<WildPrediction> predictions;
  for (std::size_t m = 0; m < dataset.motion_count(); ++m) {
    const WildSequence& seq = dataset.motion(m);
    if (seq.start_frame.value() < base || seq.end_frame.value() > last_covered) {
      ThrowInput("wild benchmark: motion sequence {} (frames {}..{}) is not covered by the "
                 "candidates (frames {}..{})",
                 seq.seq_id, seq.start_frame.value(), seq.end_frame.value(), base, last_covered);
    }
    std::vector<CandidateFrame> slice(candidates.begin() + (seq.start_frame.value() - base),
                                      candidates.begin() + (seq.end_frame.value() - base) + 1);
    for (auto& f : slice) {
      f.candidates = MergeNearbyCandidates(std::move(f.candidates), options.merge_distance);
    }
    const Eigen::Vector3d start_centre = (seq.start_head + seq.start_tail) / 2;
    WildBenchmarkSequence out;
    out.seq_id = seq.seq_id;
    out.length = seq.length();
    out.distance = std::numeric_limits<double>::infinity();

    std::vector<Track> all = TrackCandidates(slice, options.tracker);
    std::erase_if(all, [&](const Track& t) {
      return IsWeakTrack(t, options.tracker.max_weak_share);
    });
    const std::vector<Track> tracks =
        ApplySequenceRules(std::move(all), slice, options.tracker, options.departures,
                           options.rests, options.twins, options.ends);
    if (!options.tracks_dir.empty()) {
      WriteTracks(options.tracks_dir / fmt::format("seq_{}_tracks.csv", seq.seq_id), tracks,
                  options.tracker.fps);
    }
    const Track* hyp = nullptr;
    double best = std::numeric_limits<double>::infinity();
    for (const Track& t : tracks) {
      const TrackPoint* p = t.At(seq.start_frame);
      if (p == nullptr) continue;
      const double d = (p->position - start_centre).norm();
      if (d < best) best = d, hyp = &t;
    }
    if (hyp != nullptr) {
      out.predicted = true;
      out.start_distance = best;
      const TrackPoint* end = hyp->At(std::min(seq.end_frame, hyp->last_frame()));
      out.prediction = end->position;
    }
    if (options.oracle) {
      const OracleForest forest = OracleForest::Build(slice, options.tracker);
      std::vector<Eigen::Vector3d> leaves =
          forest.Leaves(seq.start_frame, start_centre, seq.end_frame);
      // The tracker's own hypothesis is one way through the ambiguities too, and it went
      // through what the forest does not have (the start rule's candidate following,
      // departures, rests, the end extension): a leaf, so that the oracle never scores below
      // the tracker on a sequence.
      if (hyp != nullptr) leaves.push_back(out.prediction);
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& leaf : leaves) {
        const double d = (leaf - seq.end_head).norm();
        if (d < nearest) nearest = d, out.prediction = leaf;
      }
      out.predicted = !leaves.empty();
    }
    if (out.predicted) {
      out.distance = (out.prediction - seq.end_head).norm();
      predictions.push_back({seq.seq_id, out.prediction, ""});
    }
    if (index && out.distance > options.failure_distance) {
      out.failure = hyp == nullptr ? WildFailure::kNoHypothesis
                                   : Classify(seq, *hyp, *index, options, out.start_distance);
      ++result.failures[out.failure];
      ++result.failures_by_bin[out.failure][WildLengthBin(out.length)];
    }
    result.sequences.push_back(out);
  }
  result.eval = EvaluateWild(dataset, predictions);
  return result;
}

std::string FormatWildFailures(const WildBenchmarkResult& result) {
  if (!result.analysed) return "";
  long total = 0;
  for (const auto& [f, n] : result.failures) total += n;
  std::string s = fmt::format("{:<40} {:>6} {:>7} {:>6} {:>8} {:>6}\n", "failure (> failure distance)",
                              "count", "share", "<=100", "101-300", ">300");
  for (const auto& [f, n] : result.failures) {
    const auto& bins = result.failures_by_bin.at(f);
    s += fmt::format("{:<40} {:>6} {:>6.0f}% {:>6} {:>8} {:>6}\n", ToString(f), n,
                     total > 0 ? 100.0 * n / total : 0.0, bins[0], bins[1], bins[2]);
  }
  s += fmt::format("{:<40} {:>6}\n", "all failures", total);
  return s;
}

}  // namespace aviary
