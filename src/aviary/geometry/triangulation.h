// Triangulation of one 3D point from its pixels in two or more views by the linear (DLT)
// method on undistorted normalized coordinates, with the reprojection error of the result.
// Degenerate inputs are reported in `status`, never returned silently as a point.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "aviary/geometry/camera.h"

namespace aviary {

struct TriangulationOptions {
  // Rays closer to parallel than this (the largest angle between any two views' rays) give
  // no depth: the point is reported as kParallelRays. Radians; 1e-4 rad is 0.1 mm of
  // parallax per metre of depth, far below any usable triangulation.
  double min_ray_angle_rad = 1e-4;
  // A point must lie at least this far in front of every camera (metres).
  double min_depth = 1e-6;
};

enum class TriangulationStatus {
  kOk,
  kTooFewViews,     // fewer than two views, or a pixel that cannot be undistorted
  kParallelRays,    // no usable parallax between the rays
  kBehindCamera,    // the solution lies behind (or on the plane of) at least one camera
};

const char* ToString(TriangulationStatus status);

struct TriangulationView {
  const Camera* camera = nullptr;  // not owned
  Eigen::Vector2d pixel;           // raw (distorted) pixel
};

struct TriangulationResult {
  TriangulationStatus status = TriangulationStatus::kTooFewViews;
  Eigen::Vector3d point_in_world = Eigen::Vector3d::Zero();
  double max_ray_angle_rad = 0;   // largest angle between two views' rays
  double rms_reprojection_error = 0;  // pixels, over the views (valid when status is kOk)
  double max_reprojection_error = 0;  // pixels
  bool ok() const { return status == TriangulationStatus::kOk; }
};

// DLT from N >= 2 views.
TriangulationResult TriangulateDlt(const std::vector<TriangulationView>& views,
                                   const TriangulationOptions& options = {});

// Convenience for two views.
TriangulationResult TriangulateDlt(const Camera& a, const Eigen::Vector2d& pixel_a,
                                   const Camera& b, const Eigen::Vector2d& pixel_b,
                                   const TriangulationOptions& options = {});

}  // namespace aviary
