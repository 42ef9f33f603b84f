// The camera model of the whole pipeline: pinhole intrinsics with OpenCV "plumb_bob"
// distortion (k1, k2, p1, p2, k3) and a `cam_from_world` pose. Pixel (0,0) is the centre of
// the top-left pixel. Distortion is removed from pixel coordinates before any epipolar or
// triangulation step; "normalized" coordinates are undistorted image-plane coordinates
// (x/z, y/z) in the camera frame.
//
// The projection and undistortion formulas are written out here rather than calling
// cv::projectPoints / cv::undistortPoints: they run per pixel in the reconstruction's inner
// loops, where OpenCV's Mat-based calls cost far more than the arithmetic, and
// cv::undistortPoints uses a fixed-count fixed-point iteration that does not reach 1e-9
// accuracy for strong distortion. Tests check both against OpenCV.
#pragma once

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "aviary/geometry/rigid3.h"

namespace aviary {

struct Intrinsics {
  int width = 0;   // image size in pixels
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
  std::array<double, 5> distortion{};     // k1, k2, p1, p2, k3 (OpenCV order)

  Eigen::Matrix3d K() const;
  bool HasDistortion() const;
};

// A 3D ray in world coordinates; `direction` has unit length.
struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;
};

class Camera {
 public:
  Camera() = default;
  Camera(std::string name, Intrinsics intrinsics, Rigid3 cam_from_world);

  const std::string& name() const { return name_; }
  const Intrinsics& intrinsics() const { return intrinsics_; }
  const Rigid3& cam_from_world() const { return cam_from_world_; }
  int width() const { return intrinsics_.width; }
  int height() const { return intrinsics_.height; }

  // Camera centre and unit viewing direction (optical axis) in world coordinates.
  Eigen::Vector3d CentreInWorld() const;
  Eigen::Vector3d ViewDirectionInWorld() const;

  // Applies distortion to normalized coordinates (camera-frame x/z, y/z).
  Eigen::Vector2d Distort(const Eigen::Vector2d& normalized) const;
  // Pixel of normalized (undistorted) coordinates, with distortion.
  Eigen::Vector2d PixelFromNormalized(const Eigen::Vector2d& normalized) const;
  // Inverse of PixelFromNormalized by Newton iteration (to ~1e-12 in normalized units).
  // Returns nullopt where the iteration does not converge (far outside the image, where
  // the distortion polynomial folds over).
  std::optional<Eigen::Vector2d> NormalizedFromPixel(const Eigen::Vector2d& pixel) const;
  // Undistorted ("ideal pinhole") pixel of a distorted pixel: K * NormalizedFromPixel.
  std::optional<Eigen::Vector2d> UndistortPixel(const Eigen::Vector2d& pixel) const;

  // Projects a world point; nullopt when it is not in front of the camera (depth <= 0).
  // The pixel may lie outside the image: use Sees() for visibility.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_in_world) const;
  // Depth of a world point along the optical axis (metres; negative = behind).
  double Depth(const Eigen::Vector3d& point_in_world) const;
  // World ray through a (distorted) pixel; nullopt where undistortion fails.
  std::optional<Ray> Unproject(const Eigen::Vector2d& pixel) const;

  // True when the point is in front of the camera (depth > min_depth), inside the region
  // where the distortion model is valid, and projects inside the image
  // ([-0.5, width-0.5) x [-0.5, height-0.5)).
  bool Sees(const Eigen::Vector3d& point_in_world, double min_depth = 1e-6) const;
  // Sees() and Project() in one: the pixel where the camera sees the point, nullopt where it
  // does not. One transform and one distortion instead of two (the pointcloud's trifocal
  // check asks both of six views for every triangulated point).
  std::optional<Eigen::Vector2d> SeenPixel(const Eigen::Vector3d& point_in_world,
                                           double min_depth = 1e-6) const;

 private:
  std::string name_;
  Intrinsics intrinsics_;
  Rigid3 cam_from_world_;
  // Largest squared normalized radius of the image (corners undistorted), with a margin:
  // beyond it the distortion polynomial is not trusted (it may fold back into the image).
  double max_normalized_radius2_ = 0;
};

}  // namespace aviary
