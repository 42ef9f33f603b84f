// For the tracker's end-to-end tests and measurements (cli tests, bench/track_scene): 3D
// candidates made from a simulated scene's truth, as an imperfect reconstruction would give
// them: body centres (midpoint of head and tail) with Gaussian noise, missed detections and
// ghosts, all seeded.
#pragma once

#include <filesystem>
#include <map>
#include <random>
#include <vector>

#include "aviary/reconstruct/candidates.h"
#include "aviary/util/csv.h"

namespace aviary::testing {

struct TruthCandidatesOptions {
  double noise_m = 0.015;         // standard deviation per axis, metres
  double miss_rate = 0.05;        // chance that a bird's candidate is missing in a frame
  double ghosts_per_frame = 0.3;  // mean number of ghost candidates a frame, anywhere
  unsigned seed = 1;
};

// Reads truth/trajectories.csv (docs/formats.md, "Simulator ground truth").
inline std::vector<CandidateFrame> CandidatesFromTruth(const std::filesystem::path& trajectories,
                                                       const TruthCandidatesOptions& o) {
  CsvReader csv(trajectories,
                {"frame", "bird_id", "head_x", "head_y", "head_z", "tail_x", "tail_y", "tail_z"});
  int col[8];
  const char* names[] = {"frame",  "bird_id", "head_x", "head_y",
                         "head_z", "tail_x",  "tail_y", "tail_z"};
  for (int i = 0; i < 8; ++i) col[i] = csv.Column(names[i]);
  std::map<long, std::vector<Eigen::Vector3d>> centres;
  while (csv.Next()) {
    const Eigen::Vector3d head(csv.Double(col[2]), csv.Double(col[3]), csv.Double(col[4]));
    const Eigen::Vector3d tail(csv.Double(col[5]), csv.Double(col[6]), csv.Double(col[7]));
    centres[csv.Int(col[0])].push_back(0.5 * (head + tail));
  }
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise_m);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::poisson_distribution<int> ghosts(o.ghosts_per_frame);
  std::vector<CandidateFrame> frames;
  if (centres.empty()) return frames;
  for (long f = centres.begin()->first; f <= centres.rbegin()->first; ++f) {
    CandidateFrame frame;
    frame.frame = frame_t(f);
    const auto it = centres.find(f);
    if (it != centres.end()) {
      for (const Eigen::Vector3d& x : it->second) {
        if (u(rng) < o.miss_rate) continue;
        Candidate c;
        c.position_in_world = x + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        c.n_points = 50;
        c.extent = Eigen::Vector3d(0.15, 0.08, 0.08);
        frame.candidates.push_back(c);
      }
    }
    for (int g = ghosts(rng); g > 0; --g) {
      Candidate c;
      c.position_in_world = {6 * u(rng), 2.4 * u(rng), 2.4 * u(rng)};
      c.extent = Eigen::Vector3d(0.05, 0.05, 0.05);
      frame.candidates.push_back(c);
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace aviary::testing
