// What `aviary calib check` prints: per camera its resolution, focal length, field of view,
// centre and viewing direction in the world; per camera pair the baseline and how much of
// one camera's view the other sees (sampled along rays through a pixel grid).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "aviary/geometry/rig.h"

namespace aviary {

struct RigSummaryOptions {
  // Depths (metres along each ray) at which the overlap of two views is sampled. A
  // non-positive max_depth means twice the largest distance between two camera centres (the
  // scene's scale), at least 1 m.
  double min_depth = 0.1;
  double max_depth = 0;
  int grid_columns = 32;  // pixel grid per view
  int grid_rows = 20;
  int depth_samples = 16;  // depths per ray, log-spaced
};

struct CameraSummary {
  std::string name;
  int width = 0, height = 0;
  double fx = 0, fy = 0;
  double horizontal_fov_deg = 0, vertical_fov_deg = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d view_direction = Eigen::Vector3d::Zero();
};

struct PairSummary {
  camera_t a, b;
  double baseline_m = 0;
  double a_seen_by_b = 0;  // fraction of a's sampled view points that b sees
  double b_seen_by_a = 0;
  bool overlap() const { return a_seen_by_b > 0 || b_seen_by_a > 0; }
};

struct RigSummary {
  double max_depth_used = 0;
  std::vector<CameraSummary> cameras;
  std::vector<PairSummary> pairs;
};

RigSummary SummarizeRig(const Rig& rig, const RigSummaryOptions& options = {});

// Human-readable tables of the summary.
std::string FormatRigSummary(const RigSummary& summary);

}  // namespace aviary
