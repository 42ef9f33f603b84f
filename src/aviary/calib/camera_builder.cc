#include "aviary/calib/camera_builder.h"

#include <Eigen/SVD>
#include <cmath>
#include <cstdlib>

#include "aviary/util/error.h"

namespace aviary::calib_internal {
namespace {

void CheckFinite(double value, const std::string& what, const std::string& field,
                 const std::string& prefix) {
  if (!std::isfinite(value)) {
    ThrowInput("{}: {} is {} (field '{}'); expected a finite number", prefix, what, value, field);
  }
}

void CheckPositiveFinite(double value, const std::string& what, const std::string& field,
                         const std::string& prefix) {
  if (!std::isfinite(value) || value <= 0) {
    ThrowInput("{}: {} is {} (field '{}'); expected a finite positive number", prefix, what,
               value, field);
  }
}

}  // namespace

bool ParseNumber(const std::string& text, double* value) {
  std::string t = text;
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  std::size_t start = 0;
  while (start < t.size() && std::isspace(static_cast<unsigned char>(t[start]))) ++start;
  t = t.substr(start);
  if (t.empty()) return false;
  std::string lower;
  for (char c : t) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == ".nan" || lower == "nan") return (*value = std::nan(""), true);
  if (lower == ".inf" || lower == "+.inf" || lower == "inf") {
    return (*value = INFINITY, true);
  }
  if (lower == "-.inf" || lower == "-inf") return (*value = -INFINITY, true);
  char* end = nullptr;
  *value = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size();
}

Camera BuildCamera(const RawCamera& raw, const std::string& source, const FieldNames& fields) {
  const std::string prefix =
      fmt::format("{}: camera '{}'", source, raw.label.empty() ? raw.name : raw.label);
  if (raw.name.empty()) ThrowInput("{}: a camera has an empty name", source);
  for (const auto& [value, what] : {std::pair{raw.width, "image width"}, {raw.height, "image height"}}) {
    if (!std::isfinite(value) || value <= 0 || value != std::floor(value)) {
      ThrowInput("{}: {} is {} (field '{}'); expected a positive whole number of pixels",
                 prefix, what, value, fields.size);
    }
  }
  CheckPositiveFinite(raw.fx, "focal length fx", fields.focal, prefix);
  CheckPositiveFinite(raw.fy, "focal length fy", fields.focal, prefix);
  CheckFinite(raw.cx, "principal point cx", fields.focal, prefix);
  CheckFinite(raw.cy, "principal point cy", fields.focal, prefix);
  static const char* kDistortionNames[] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 5; ++i) {
    CheckFinite(raw.distortion[i], fmt::format("distortion {}", kDistortionNames[i]),
                fields.distortion, prefix);
  }
  if (!raw.rotation.allFinite()) {
    ThrowInput("{}: rotation has a non-finite entry (field '{}')", prefix, fields.rotation);
  }
  for (int i = 0; i < 3; ++i) {
    CheckFinite(raw.translation(i), fmt::format("translation[{}]", i), fields.translation, prefix);
  }
  const double deviation =
      (raw.rotation.transpose() * raw.rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  // Files written by hand or printed with 5 significant digits (the EuRoC chains, many lab
  // scripts) are orthonormal to ~1e-5 only; 1e-3 still catches a matrix that is not a rotation
  // (a scaled, sheared or mistyped one) while re-orthonormalising the merely rounded ones.
  if (deviation > 1e-3 || raw.rotation.determinant() <= 0) {
    ThrowInput(
        "{}: rotation (field '{}') is not a rotation matrix: |R^T R - I| = {:.3g}, det = {:.6g}; "
        "expected orthonormal with det +1",
        prefix, fields.rotation, deviation, raw.rotation.determinant());
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(raw.rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Rigid3 cam_from_world{svd.matrixU() * svd.matrixV().transpose(), raw.translation};

  Intrinsics intrinsics;
  intrinsics.width = static_cast<int>(raw.width);
  intrinsics.height = static_cast<int>(raw.height);
  intrinsics.fx = raw.fx;
  intrinsics.fy = raw.fy;
  intrinsics.cx = raw.cx;
  intrinsics.cy = raw.cy;
  intrinsics.distortion = raw.distortion;
  return Camera(raw.name, intrinsics, cam_from_world);
}

}  // namespace aviary::calib_internal
