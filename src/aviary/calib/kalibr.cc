// Kalibr camchain YAML: cam0..camN, each with camera_model (pinhole), intrinsics
// [fx, fy, cx, cy], distortion_model (radtan) and distortion_coeffs [k1, k2, p1, p2],
// resolution [w, h], and the pose as T_cam_imu or T_cam_body (4x4, world -> camera). A file
// with only Kalibr's chained T_cn_cnm1 is read with cam0 as the world frame.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>

#include "aviary/calib/calibration_io.h"
#include "aviary/calib/camera_builder.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

using calib_internal::ParseNumber;

std::string Where(const std::string& source, const YAML::Node& node) {
  const auto mark = node.Mark();
  if (mark.line < 0) return source;
  return fmt::format("{}:{}", source, mark.line + 1);
}

std::vector<double> ReadNumbers(const YAML::Node& cam, const std::string& key, std::size_t count,
                                const std::string& source, const std::string& camera) {
  const YAML::Node node = cam[key];
  if (!node) ThrowInput("{}: camera '{}': missing key '{}'", Where(source, cam), camera, key);
  if (!node.IsSequence() || node.size() != count) {
    ThrowInput("{}: camera '{}': '{}' must be a list of {} numbers", Where(source, node), camera,
               key, count);
  }
  std::vector<double> values;
  for (const auto& element : node) {
    double v;
    if (!element.IsScalar() || !ParseNumber(element.Scalar(), &v)) {
      ThrowInput("{}: camera '{}': '{}' has a non-number entry", Where(source, element), camera, key);
    }
    values.push_back(v);
  }
  return values;
}

Eigen::Matrix4d ReadMatrix4(const YAML::Node& cam, const std::string& key,
                            const std::string& source, const std::string& camera) {
  const YAML::Node node = cam[key];
  if (!node.IsSequence() || node.size() != 4) {
    ThrowInput("{}: camera '{}': '{}' must be a 4x4 matrix (4 rows of 4 numbers)",
               Where(source, node), camera, key);
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    const YAML::Node row = node[r];
    if (!row.IsSequence() || row.size() != 4) {
      ThrowInput("{}: camera '{}': row {} of '{}' must have 4 numbers", Where(source, row), camera,
                 r, key);
    }
    for (int c = 0; c < 4; ++c) {
      double v;
      if (!row[c].IsScalar() || !ParseNumber(row[c].Scalar(), &v)) {
        ThrowInput("{}: camera '{}': '{}' has a non-number entry", Where(source, row), camera, key);
      }
      m(r, c) = v;
    }
  }
  return m;
}

}  // namespace

Rig ParseKalibr(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    ThrowInput("{}:{}: invalid YAML: {}", source, e.mark.line + 1, e.msg);
  }
  if (!root.IsMap()) ThrowInput("{}: expected a map of cameras cam0, cam1, ...", source);
  // Order cameras by the number after "cam" (cam10 after cam9).
  std::map<int, std::pair<std::string, YAML::Node>> by_index;
  for (const auto& item : root) {
    const std::string key = item.first.as<std::string>();
    if (key.rfind("cam", 0) != 0 || key.size() == 3 ||
        !std::all_of(key.begin() + 3, key.end(), ::isdigit)) {
      ThrowInput("{}: unexpected top-level key '{}'; expected cam0, cam1, ...",
                 Where(source, item.first), key);
    }
    by_index[std::stoi(key.substr(3))] = {key, item.second};
  }
  if (by_index.empty()) ThrowInput("{}: no cameras (expected cam0, cam1, ...)", source);

  const calib_internal::FieldNames fields{"resolution", "intrinsics", "distortion_coeffs",
                                          "T_cam_imu", "T_cam_imu"};
  std::vector<Camera> cameras;
  Rigid3 previous_cam_from_world;  // for T_cn_cnm1 chains
  for (const auto& [index, entry] : by_index) {
    const auto& [name, cam] = entry;
    if (!cam.IsMap()) ThrowInput("{}: camera '{}' must be a map", Where(source, cam), name);
    if (cam["camera_model"] && cam["camera_model"].as<std::string>() != "pinhole") {
      ThrowInput("{}: camera '{}': camera_model '{}' is not supported; expected 'pinhole'",
                 Where(source, cam["camera_model"]), name, cam["camera_model"].as<std::string>());
    }
    calib_internal::RawCamera raw;
    // The camera's name: the first component of its rostopic ("/left/image_raw" -> "left"),
    // which Aviary also writes, else the key (cam0, ...).
    raw.name = name;
    raw.label = name;
    if (cam["rostopic"] && cam["rostopic"].IsScalar()) {
      const std::string topic = cam["rostopic"].Scalar();
      const auto begin = topic.find_first_not_of('/');
      if (begin != std::string::npos) raw.name = topic.substr(begin, topic.find('/', begin) - begin);
    }
    const auto intrinsics = ReadNumbers(cam, "intrinsics", 4, source, name);
    raw.fx = intrinsics[0];
    raw.fy = intrinsics[1];
    raw.cx = intrinsics[2];
    raw.cy = intrinsics[3];
    const auto resolution = ReadNumbers(cam, "resolution", 2, source, name);
    raw.width = resolution[0];
    raw.height = resolution[1];
    const std::string model =
        cam["distortion_model"] ? cam["distortion_model"].as<std::string>() : "radtan";
    if (model == "radtan") {
      const auto d = ReadNumbers(cam, "distortion_coeffs", 4, source, name);
      raw.distortion = {d[0], d[1], d[2], d[3], 0.0};
    } else if (model != "none") {
      ThrowInput("{}: camera '{}': distortion_model '{}' is not supported; expected 'radtan'",
                 Where(source, cam["distortion_model"]), name, model);
    }
    calib_internal::FieldNames these = fields;
    Eigen::Matrix4d t;
    if (cam["T_cam_imu"]) {
      t = ReadMatrix4(cam, "T_cam_imu", source, name);
    } else if (cam["T_cam_body"]) {
      t = ReadMatrix4(cam, "T_cam_body", source, name);
      these.rotation = these.translation = "T_cam_body";
    } else if (cam["T_cn_cnm1"] && !cameras.empty()) {
      const Eigen::Matrix4d chain = ReadMatrix4(cam, "T_cn_cnm1", source, name);
      these.rotation = these.translation = "T_cn_cnm1";
      const Rigid3 cn_from_cnm1{chain.topLeftCorner<3, 3>(), chain.topRightCorner<3, 1>()};
      const Rigid3 composed = cn_from_cnm1 * previous_cam_from_world;
      t.setIdentity();
      t.topLeftCorner<3, 3>() = composed.rotation;
      t.topRightCorner<3, 1>() = composed.translation;
    } else if (cameras.empty()) {
      t.setIdentity();  // the first camera of a T_cn_cnm1 chain (or a lone camera) is the world
    } else {
      ThrowInput("{}: camera '{}': missing key 'T_cam_imu' (or T_cam_body, or T_cn_cnm1 chain)",
                 Where(source, cam), name);
    }
    if (!t.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-9)) {
      ThrowInput("{}: camera '{}': last row of '{}' must be [0, 0, 0, 1]", Where(source, cam), name,
                 these.rotation);
    }
    raw.rotation = t.topLeftCorner<3, 3>();
    raw.translation = t.topRightCorner<3, 1>();
    cameras.push_back(calib_internal::BuildCamera(raw, source, these));
    previous_cam_from_world = cameras.back().cam_from_world();
  }
  return Rig(std::move(cameras));
}

std::string FormatKalibr(const Rig& rig) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  for (std::size_t i = 0; i < rig.size(); ++i) {
    const Camera& camera = rig.cameras()[i];
    const Intrinsics& in = camera.intrinsics();
    if (in.distortion[4] != 0.0) {
      ThrowInput("camera '{}' has k3 = {}; Kalibr's radtan model has no k3, so this rig cannot "
                 "be written as Kalibr (use anipose TOML or OpenCV YAML)",
                 camera.name(), in.distortion[4]);
    }
    const Rigid3& pose = camera.cam_from_world();
    out << YAML::Key << fmt::format("cam{}", i) << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "T_cam_imu" << YAML::Value << YAML::BeginSeq;
    for (int r = 0; r < 4; ++r) {
      out << YAML::Flow << YAML::BeginSeq;
      for (int c = 0; c < 4; ++c) {
        out << (r < 3 ? (c < 3 ? pose.rotation(r, c) : pose.translation(r)) : (c < 3 ? 0.0 : 1.0));
      }
      out << YAML::EndSeq;
    }
    out << YAML::EndSeq;
    out << YAML::Key << "camera_model" << YAML::Value << "pinhole";
    out << YAML::Key << "distortion_coeffs" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << in.distortion[0] << in.distortion[1] << in.distortion[2] << in.distortion[3]
        << YAML::EndSeq;
    out << YAML::Key << "distortion_model" << YAML::Value << "radtan";
    out << YAML::Key << "intrinsics" << YAML::Value << YAML::Flow << YAML::BeginSeq << in.fx
        << in.fy << in.cx << in.cy << YAML::EndSeq;
    out << YAML::Key << "resolution" << YAML::Value << YAML::Flow << YAML::BeginSeq << in.width
        << in.height << YAML::EndSeq;
    out << YAML::Key << "rostopic" << YAML::Value << fmt::format("/{}/image_raw", camera.name());
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace aviary
