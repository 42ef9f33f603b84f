// Driving the simulated birds with external 3D trajectories (for example the real jackdaw
// flock of Ling et al. 2019 in ../shared/data/jackdaw-ling2019/) instead of the behaviour
// model. Input: a CSV with columns id (or bird_id), t (seconds), x, y, z (metres), any rate,
// any order; other columns are ignored. Each bird's samples are resampled to the frame rate
// by linear interpolation; a bird is present from its first to its last sample, and absent
// across gaps longer than `max_gap_s`.
#pragma once

#include <filesystem>
#include <vector>

#include "aviary/sim/behaviour.h"

namespace aviary {

struct ExternalTrajectoryOptions {
  // Scale (uniformly) and translate all trajectories so that they fill the aviary volume
  // minus `margin_m` on every side. Without it, every sample must already lie inside.
  bool fit_volume = false;
  double margin_m = 0.3;
  double max_gap_s = 0.5;
  // At most this many seconds from the first sample (<= 0: all of them).
  double max_duration_s = 0;
};

struct ExternalTrajectories {
  std::vector<long> source_ids;       // the file's id of each bird (bird k = source_ids[k])
  std::vector<FramePoses> poses;      // [frame][bird]; `present` false outside its samples
  std::vector<TruePeriod> periods;    // one motion period per bird and stretch of presence
  double scale = 1;                   // applied by fit_volume (1 otherwise)
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // world = scale * file + offset
};

ExternalTrajectories LoadExternalTrajectories(const std::filesystem::path& path, double fps,
                                              const Eigen::Vector3d& aviary_size,
                                              const ExternalTrajectoryOptions& options);

}  // namespace aviary
