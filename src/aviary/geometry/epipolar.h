// Epipolar geometry between two cameras of a rig, on undistorted ("ideal pinhole") pixel
// coordinates: distortion is removed first (Camera::UndistortPixel), then x_b^T F x_a = 0.
#pragma once

#include <optional>

#include <Eigen/Core>

#include "aviary/geometry/camera.h"

namespace aviary {

// Fundamental matrix F with x_b^T F x_a = 0 for undistorted pixels x_a in `a` and x_b in
// `b` (homogeneous). Scaled to unit Frobenius norm. Undefined (zero) for coincident centres.
Eigen::Matrix3d FundamentalMatrix(const Camera& a, const Camera& b);

// The epipolar line in b's undistorted pixels of an undistorted pixel of a: (l0, l1, l2)
// with l0^2 + l1^2 = 1, so that l . (u, v, 1) is a signed distance in pixels.
Eigen::Vector3d EpipolarLine(const Eigen::Matrix3d& f_b_from_a,
                             const Eigen::Vector2d& undistorted_pixel_a);

// Distance in b's pixels from the (distorted, raw) pixel `pixel_b` to the epipolar line of
// the raw pixel `pixel_a`; nullopt where either pixel cannot be undistorted.
std::optional<double> EpipolarDistance(const Camera& a, const Camera& b,
                                       const Eigen::Vector2d& pixel_a,
                                       const Eigen::Vector2d& pixel_b);

}  // namespace aviary
