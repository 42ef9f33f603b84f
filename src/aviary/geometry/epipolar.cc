#include "aviary/geometry/epipolar.h"

#include <cmath>

namespace aviary {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

}  // namespace

Eigen::Matrix3d FundamentalMatrix(const Camera& a, const Camera& b) {
  // b_from_a = b_from_world * world_from_a; E = [t]x R; F = K_b^-T E K_a^-1.
  const Rigid3 b_from_a = b.cam_from_world() * a.cam_from_world().Inverse();
  const Eigen::Matrix3d essential = Skew(b_from_a.translation) * b_from_a.rotation;
  Eigen::Matrix3d f = b.intrinsics().K().inverse().transpose() * essential *
                      a.intrinsics().K().inverse();
  const double norm = f.norm();
  return norm > 0 ? Eigen::Matrix3d(f / norm) : f;
}

Eigen::Vector3d EpipolarLine(const Eigen::Matrix3d& f_b_from_a,
                             const Eigen::Vector2d& undistorted_pixel_a) {
  Eigen::Vector3d line = f_b_from_a * undistorted_pixel_a.homogeneous();
  const double scale = std::hypot(line.x(), line.y());
  return scale > 0 ? Eigen::Vector3d(line / scale) : line;
}

std::optional<double> EpipolarDistance(const Camera& a, const Camera& b,
                                       const Eigen::Vector2d& pixel_a,
                                       const Eigen::Vector2d& pixel_b) {
  const auto ua = a.UndistortPixel(pixel_a);
  const auto ub = b.UndistortPixel(pixel_b);
  if (!ua || !ub) return std::nullopt;
  const Eigen::Vector3d line = EpipolarLine(FundamentalMatrix(a, b), *ua);
  return std::abs(line.dot(ub->homogeneous()));
}

}  // namespace aviary
