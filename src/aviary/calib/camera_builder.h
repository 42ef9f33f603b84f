// Shared by the calibration readers: the raw values of one camera as read from a file, and
// their validation into a Camera with messages that name the file, camera and field.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "aviary/geometry/camera.h"

namespace aviary::calib_internal {

// Names of the fields in the file's own vocabulary, for error messages.
struct FieldNames {
  std::string size;         // e.g. "resolution" or "size"
  std::string focal;        // e.g. "intrinsics" or "matrix"
  std::string distortion;   // e.g. "distortion_coeffs"
  std::string rotation;     // e.g. "T_cam_imu" or "rotation"
  std::string translation;  // e.g. "T_cam_imu" or "translation"
};

struct RawCamera {
  std::string name;
  std::string label;  // how the file refers to the camera ("cam3"), if not by its name
  double width = 0, height = 0;  // as read (doubles so that 1920.5 is caught, not truncated)
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 5> distortion{};
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // cam_from_world
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// Validates and converts; the rotation is replaced by the nearest rotation matrix (SVD)
// when it is orthonormal within 1e-3 (rounded files), and rejected otherwise.
Camera BuildCamera(const RawCamera& raw, const std::string& source, const FieldNames& fields);

// Parses a number the way YAML and users write it: "1.5", "nan", ".nan", "inf", ".inf".
// Returns false for anything else.
bool ParseNumber(const std::string& text, double* value);

}  // namespace aviary::calib_internal
