#include "aviary/geometry/triangulation.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace aviary {

const char* ToString(TriangulationStatus status) {
  switch (status) {
    case TriangulationStatus::kOk:
      return "ok";
    case TriangulationStatus::kTooFewViews:
      return "too few views";
    case TriangulationStatus::kParallelRays:
      return "parallel rays";
    case TriangulationStatus::kBehindCamera:
      return "behind a camera";
  }
  return "unknown";
}

TriangulationResult TriangulateDlt(const std::vector<TriangulationView>& views,
                                   const TriangulationOptions& options) {
  TriangulationResult result;
  if (views.size() < 2) return result;

  // Rows of the DLT system in normalized coordinates: x * P3 - P1 = 0, y * P3 - P2 = 0,
  // where P = [R | t] (K and distortion already removed). Normalized coordinates keep the
  // system well conditioned without Hartley's pixel normalisation.
  Eigen::MatrixXd a(2 * views.size(), 4);
  std::vector<Eigen::Vector3d> directions;
  directions.reserve(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Camera& camera = *views[i].camera;
    const auto normalized = camera.NormalizedFromPixel(views[i].pixel);
    if (!normalized) return result;
    const Eigen::Matrix<double, 3, 4> p = camera.cam_from_world().Matrix3x4();
    a.row(2 * i) = normalized->x() * p.row(2) - p.row(0);
    a.row(2 * i + 1) = normalized->y() * p.row(2) - p.row(1);
    directions.push_back(
        (camera.cam_from_world().rotation.transpose() * normalized->homogeneous()).normalized());
  }
  for (std::size_t i = 0; i < directions.size(); ++i) {
    for (std::size_t j = i + 1; j < directions.size(); ++j) {
      const double angle = std::atan2(directions[i].cross(directions[j]).norm(),
                                      directions[i].dot(directions[j]));
      result.max_ray_angle_rad = std::max(result.max_ray_angle_rad, angle);
    }
  }
  if (result.max_ray_angle_rad < options.min_ray_angle_rad) {
    result.status = TriangulationStatus::kParallelRays;
    return result;
  }
  // Each row pair has unit-ish scale; the solution is the right singular vector of the
  // smallest singular value.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d x = svd.matrixV().col(3);
  if (std::abs(x(3)) < 1e-15 * x.head<3>().norm()) {
    result.status = TriangulationStatus::kParallelRays;  // point at infinity
    return result;
  }
  result.point_in_world = x.head<3>() / x(3);
  double sum2 = 0;
  for (const auto& view : views) {
    if (!(view.camera->Depth(result.point_in_world) > options.min_depth)) {
      result.status = TriangulationStatus::kBehindCamera;
      return result;
    }
    const auto pixel = view.camera->Project(result.point_in_world);
    const double error = (*pixel - view.pixel).norm();
    sum2 += error * error;
    result.max_reprojection_error = std::max(result.max_reprojection_error, error);
  }
  result.rms_reprojection_error = std::sqrt(sum2 / static_cast<double>(views.size()));
  result.status = TriangulationStatus::kOk;
  return result;
}

TriangulationResult TriangulateDlt(const Camera& a, const Eigen::Vector2d& pixel_a,
                                   const Camera& b, const Eigen::Vector2d& pixel_b,
                                   const TriangulationOptions& options) {
  return TriangulateDlt({{&a, pixel_a}, {&b, pixel_b}}, options);
}

}  // namespace aviary
