#include "aviary/geometry/camera.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace aviary {
namespace {

// Largest radius up to which the radial part r * (1 + k1 r^2 + k2 r^4 + k3 r^6) still
// increases; beyond it the model folds over and projections are meaningless.
double RadialFoldRadius(const std::array<double, 5>& d) {
  const double k1 = d[0], k2 = d[1], k3 = d[4];
  for (double r = 0.0; r < 20.0; r += 1e-3) {
    const double r2 = r * r;
    if (1 + 3 * k1 * r2 + 5 * k2 * r2 * r2 + 7 * k3 * r2 * r2 * r2 <= 0) return r;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

Eigen::Matrix3d Intrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

bool Intrinsics::HasDistortion() const {
  return std::any_of(distortion.begin(), distortion.end(), [](double v) { return v != 0.0; });
}

Camera::Camera(std::string name, Intrinsics intrinsics, Rigid3 cam_from_world)
    : name_(std::move(name)), intrinsics_(intrinsics), cam_from_world_(cam_from_world) {
  max_normalized_radius2_ = std::numeric_limits<double>::infinity();
  if (!intrinsics_.HasDistortion() || intrinsics_.width <= 0 || intrinsics_.height <= 0) return;
  // The image's extent in normalized coordinates: its corners and edge midpoints undistorted.
  const double w = intrinsics_.width - 0.5, h = intrinsics_.height - 0.5;
  double image_r2 = 0;
  bool all_converged = true;
  for (const Eigen::Vector2d& pixel :
       {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(w, -0.5), Eigen::Vector2d(-0.5, h),
        Eigen::Vector2d(w, h), Eigen::Vector2d(w / 2, -0.5), Eigen::Vector2d(w / 2, h),
        Eigen::Vector2d(-0.5, h / 2), Eigen::Vector2d(w, h / 2)}) {
    if (auto n = NormalizedFromPixel(pixel)) {
      image_r2 = std::max(image_r2, n->squaredNorm());
    } else {
      all_converged = false;
    }
  }
  const double fold = RadialFoldRadius(intrinsics_.distortion);
  const double limit2 = fold * fold;
  // 1.5x the image's radius (squared: 2.25) keeps points just outside the frame classifiable.
  max_normalized_radius2_ = all_converged ? std::min(2.25 * image_r2, limit2) : limit2;
}

Eigen::Vector3d Camera::CentreInWorld() const {
  return -cam_from_world_.rotation.transpose() * cam_from_world_.translation;
}

Eigen::Vector3d Camera::ViewDirectionInWorld() const {
  return cam_from_world_.rotation.row(2).transpose();
}

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& n) const {
  const auto& d = intrinsics_.distortion;
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  return {x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x),
          y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y};
}

Eigen::Vector2d Camera::PixelFromNormalized(const Eigen::Vector2d& normalized) const {
  const Eigen::Vector2d d = Distort(normalized);
  return {intrinsics_.fx * d.x() + intrinsics_.cx, intrinsics_.fy * d.y() + intrinsics_.cy};
}

std::optional<Eigen::Vector2d> Camera::NormalizedFromPixel(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d target((pixel.x() - intrinsics_.cx) / intrinsics_.fx,
                               (pixel.y() - intrinsics_.cy) / intrinsics_.fy);
  if (!intrinsics_.HasDistortion()) return target;
  const auto& d = intrinsics_.distortion;
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  Eigen::Vector2d x = target;
  // Newton's method on Distort(x) = target, with the analytic Jacobian.
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector2d residual = Distort(x) - target;
    if (residual.squaredNorm() < 1e-30) return x;
    const double u = x.x(), v = x.y();
    const double r2 = u * u + v * v;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial = k1 + r2 * (2 * k2 + r2 * 3 * k3);  // d radial / d r2
    Eigen::Matrix2d jacobian;
    jacobian << radial + 2 * u * u * dradial + 2 * p1 * v + 6 * p2 * u,
        2 * u * v * dradial + 2 * p1 * u + 2 * p2 * v,
        2 * u * v * dradial + 2 * p1 * u + 2 * p2 * v,
        radial + 2 * v * v * dradial + 6 * p1 * v + 2 * p2 * u;
    const double det = jacobian.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-12) return std::nullopt;
    x -= jacobian.inverse() * residual;
    if (!x.allFinite()) return std::nullopt;
  }
  if ((Distort(x) - target).norm() < 1e-12) return x;
  return std::nullopt;
}

std::optional<Eigen::Vector2d> Camera::UndistortPixel(const Eigen::Vector2d& pixel) const {
  auto n = NormalizedFromPixel(pixel);
  if (!n) return std::nullopt;
  return Eigen::Vector2d(intrinsics_.fx * n->x() + intrinsics_.cx,
                         intrinsics_.fy * n->y() + intrinsics_.cy);
}

double Camera::Depth(const Eigen::Vector3d& point_in_world) const {
  return (cam_from_world_ * point_in_world).z();
}

std::optional<Eigen::Vector2d> Camera::Project(const Eigen::Vector3d& point_in_world) const {
  const Eigen::Vector3d p = cam_from_world_ * point_in_world;
  if (!(p.z() > 0)) return std::nullopt;
  return PixelFromNormalized(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
}

std::optional<Ray> Camera::Unproject(const Eigen::Vector2d& pixel) const {
  auto n = NormalizedFromPixel(pixel);
  if (!n) return std::nullopt;
  const Eigen::Vector3d direction_in_cam(n->x(), n->y(), 1.0);
  return Ray{CentreInWorld(), (cam_from_world_.rotation.transpose() * direction_in_cam).normalized()};
}

bool Camera::Sees(const Eigen::Vector3d& point_in_world, double min_depth) const {
  return SeenPixel(point_in_world, min_depth).has_value();
}

std::optional<Eigen::Vector2d> Camera::SeenPixel(const Eigen::Vector3d& point_in_world,
                                                 double min_depth) const {
  const Eigen::Vector3d p = cam_from_world_ * point_in_world;
  if (!(p.z() > min_depth)) return std::nullopt;
  const Eigen::Vector2d n(p.x() / p.z(), p.y() / p.z());
  if (n.squaredNorm() > max_normalized_radius2_) return std::nullopt;
  const Eigen::Vector2d pixel = PixelFromNormalized(n);  // as Project() computes it
  if (pixel.x() >= -0.5 && pixel.x() < intrinsics_.width - 0.5 && pixel.y() >= -0.5 &&
      pixel.y() < intrinsics_.height - 0.5) {
    return pixel;
  }
  return std::nullopt;
}

}  // namespace aviary
