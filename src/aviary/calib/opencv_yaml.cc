// OpenCV FileStorage YAML. Aviary's layout (docs/formats.md):
//   aviary_format_version: 1
//   cameras: a sequence of maps with name, image_width, image_height, camera_matrix (3x3),
//            distortion_coefficients (1x5 or 5x1), rotation_matrix (3x3, cam_from_world),
//            translation (3x1, metres)
// A single camera's calibrateCamera output (image_width, image_height, camera_matrix,
// distortion_coefficients at the top level, as OpenCV's calibration sample writes) is also
// read: one camera, named after the file, at the world origin.
#include <opencv2/core.hpp>
#include <spdlog/spdlog.h>

#include <filesystem>

#include "aviary/calib/calibration_io.h"
#include "aviary/calib/camera_builder.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

constexpr int kOpenCvAviaryVersion = 1;

cv::Mat ReadMatrix(const cv::FileNode& camera, const std::string& key, int rows, int cols,
                   const std::string& prefix) {
  const cv::FileNode node = camera[key];
  if (node.empty()) ThrowInput("{}: missing key '{}'", prefix, key);
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    ThrowInput("{}: '{}' is not a matrix: {}", prefix, key, e.msg);
  }
  if (m.empty()) ThrowInput("{}: '{}' must be an !!opencv-matrix", prefix, key);
  const bool shape_ok = (m.rows == rows && m.cols == cols) || (m.rows == cols && m.cols == rows &&
                                                               (rows == 1 || cols == 1));
  if (!shape_ok) {
    ThrowInput("{}: '{}' is {}x{}; expected {}x{}", prefix, key, m.rows, m.cols, rows, cols);
  }
  cv::Mat d;
  m.convertTo(d, CV_64F);
  return d.reshape(1, rows);
}

double ReadScalar(const cv::FileNode& camera, const std::string& key, const std::string& prefix) {
  const cv::FileNode node = camera[key];
  if (node.empty()) ThrowInput("{}: missing key '{}'", prefix, key);
  if (!node.isInt() && !node.isReal()) ThrowInput("{}: '{}' must be a number", prefix, key);
  return node.real();
}

calib_internal::RawCamera ReadIntrinsics(const cv::FileNode& node, const std::string& prefix) {
  calib_internal::RawCamera raw;
  raw.width = ReadScalar(node, "image_width", prefix);
  raw.height = ReadScalar(node, "image_height", prefix);
  const cv::Mat k = ReadMatrix(node, "camera_matrix", 3, 3, prefix);
  if (k.at<double>(0, 1) != 0 || k.at<double>(1, 0) != 0 || k.at<double>(2, 0) != 0 ||
      k.at<double>(2, 1) != 0 || k.at<double>(2, 2) != 1) {
    ThrowInput("{}: 'camera_matrix' must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)", prefix);
  }
  raw.fx = k.at<double>(0, 0);
  raw.fy = k.at<double>(1, 1);
  raw.cx = k.at<double>(0, 2);
  raw.cy = k.at<double>(1, 2);
  const cv::FileNode dist_node = node["distortion_coefficients"];
  cv::Mat dist_raw;
  if (!dist_node.empty()) dist_node >> dist_raw;
  const int n = static_cast<int>(dist_raw.total());
  if (n != 4 && n != 5) {
    ThrowInput("{}: 'distortion_coefficients' must hold 4 or 5 numbers (k1 k2 p1 p2 [k3])",
               prefix);
  }
  const cv::Mat dist = ReadMatrix(node, "distortion_coefficients", 1, n, prefix);
  for (int i = 0; i < n; ++i) raw.distortion[i] = dist.at<double>(0, i);
  return raw;
}

const calib_internal::FieldNames kFields{"image_width/image_height", "camera_matrix",
                                         "distortion_coefficients", "rotation_matrix",
                                         "translation"};

}  // namespace

Rig ParseOpenCvYaml(const std::string& text, const std::string& source) {
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    ThrowInput("{}: invalid OpenCV FileStorage YAML: {}", source, e.msg);
  }
  if (!fs.isOpened()) ThrowInput("{}: cannot parse as OpenCV FileStorage YAML", source);
  const cv::FileNode root = fs.root();
  const cv::FileNode cameras_node = root["cameras"];
  std::vector<Camera> cameras;
  if (cameras_node.empty()) {
    if (root["camera_matrix"].empty()) {
      ThrowInput("{}: expected a 'cameras' sequence (Aviary's layout) or a single camera's "
                 "'camera_matrix'",
                 source);
    }
    calib_internal::RawCamera raw =
        ReadIntrinsics(root, fmt::format("{}", source));
    raw.name = std::filesystem::path(source).stem().string();
    spdlog::warn("{}: single-camera calibration without extrinsics: camera '{}' at the world "
                 "origin",
                 source, raw.name);
    cameras.push_back(calib_internal::BuildCamera(raw, source, kFields));
    return Rig(std::move(cameras));
  }
  if (!root["aviary_format_version"].empty()) {
    const int version = static_cast<int>(root["aviary_format_version"].real());
    if (version != kOpenCvAviaryVersion) {
      ThrowInput("{}: aviary_format_version {} is not supported (this Aviary reads version {})",
                 source, version, kOpenCvAviaryVersion);
    }
  }
  if (!cameras_node.isSeq() || cameras_node.size() == 0) {
    ThrowInput("{}: 'cameras' must be a non-empty sequence of camera maps", source);
  }
  int index = 0;
  for (const cv::FileNode& node : cameras_node) {
    std::string name;
    if (!node["name"].empty() && node["name"].isString()) name = node["name"].string();
    const std::string label = name.empty() ? fmt::format("#{}", index) : name;
    const std::string prefix = fmt::format("{}: camera '{}'", source, label);
    if (name.empty()) ThrowInput("{}: missing key 'name' (a string)", prefix);
    calib_internal::RawCamera raw = ReadIntrinsics(node, prefix);
    raw.name = name;
    const cv::Mat r = ReadMatrix(node, "rotation_matrix", 3, 3, prefix);
    const cv::Mat t = ReadMatrix(node, "translation", 3, 1, prefix);
    for (int i = 0; i < 3; ++i) {
      raw.translation(i) = t.at<double>(i, 0);
      for (int j = 0; j < 3; ++j) raw.rotation(i, j) = r.at<double>(i, j);
    }
    cameras.push_back(calib_internal::BuildCamera(raw, source, kFields));
    ++index;
  }
  return Rig(std::move(cameras));
}

std::string FormatOpenCvYaml(const Rig& rig) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY |
                                 cv::FileStorage::FORMAT_YAML);
  fs << "aviary_format_version" << kOpenCvAviaryVersion;
  fs << "units" << "m";
  fs << "cameras" << "[";
  for (const Camera& camera : rig.cameras()) {
    const Intrinsics& in = camera.intrinsics();
    cv::Mat k = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
    cv::Mat dist(1, 5, CV_64F);
    for (int i = 0; i < 5; ++i) dist.at<double>(0, i) = in.distortion[i];
    cv::Mat r(3, 3, CV_64F), t(3, 1, CV_64F);
    for (int i = 0; i < 3; ++i) {
      t.at<double>(i, 0) = camera.cam_from_world().translation(i);
      for (int j = 0; j < 3; ++j) r.at<double>(i, j) = camera.cam_from_world().rotation(i, j);
    }
    fs << "{";
    fs << "name" << camera.name();
    fs << "image_width" << in.width << "image_height" << in.height;
    fs << "camera_matrix" << k << "distortion_coefficients" << dist;
    fs << "rotation_matrix" << r << "translation" << t;
    fs << "}";
  }
  fs << "]";
  return fs.releaseAndGetString();
}

}  // namespace aviary
