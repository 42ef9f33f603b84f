// Rigid transforms between 3D frames. Names follow `target_from_source`: a point in the
// source frame maps to the target frame as X_target = rotation * X_source + translation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace aviary {

struct Rigid3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const {
    return rotation * point + translation;
  }
  // a_from_c = a_from_b * b_from_c
  Rigid3 operator*(const Rigid3& other) const {
    return {rotation * other.rotation, rotation * other.translation + translation};
  }
  Rigid3 Inverse() const {
    const Eigen::Matrix3d r_t = rotation.transpose();
    return {r_t, -r_t * translation};
  }
  // The 3x4 matrix [R | t].
  Eigen::Matrix<double, 3, 4> Matrix3x4() const {
    Eigen::Matrix<double, 3, 4> m;
    m << rotation, translation;
    return m;
  }
};

}  // namespace aviary

namespace aviary {

// Pose of a camera at `centre` looking at `target`, with image "up" as close to `up` as
// possible (camera frame: x right, y down, z forward, as OpenCV). Centre and target must
// differ, and the viewing direction must not be parallel to `up`.
inline Rigid3 CamFromWorldLookingAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                                    const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) {
  const Eigen::Vector3d forward = (target - centre).normalized();
  const Eigen::Vector3d right = forward.cross(up).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Rigid3 cam_from_world;
  cam_from_world.rotation.row(0) = right.transpose();
  cam_from_world.rotation.row(1) = down.transpose();
  cam_from_world.rotation.row(2) = forward.transpose();
  cam_from_world.translation = -cam_from_world.rotation * centre;
  return cam_from_world;
}

}  // namespace aviary
