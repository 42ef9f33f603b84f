// anipose calibration.toml: one table per camera ([cam_0], [cam_1], ...) with name,
// size = [width, height], matrix (3x3 K), distortions (k1, k2, p1, p2, k3), rotation
// (Rodrigues vector, cam_from_world) and translation; an optional [metadata] table.
// Aviary writes translations in metres and adds aviary_format_version to [metadata].
#include <toml++/toml.h>

#include <Eigen/Geometry>
#include <map>
#include <sstream>

#include "aviary/calib/calibration_io.h"
#include "aviary/calib/camera_builder.h"
#include "aviary/util/error.h"
#include "aviary/util/version.h"

namespace aviary {
namespace {

constexpr int kAniposeAviaryVersion = 1;

std::string Where(const std::string& source, const toml::node& node) {
  return fmt::format("{}:{}", source, node.source().begin.line);
}

// Reads an array of `count` numbers at `key` of `table`.
std::vector<double> Numbers(const toml::table& table, const std::string& key, std::size_t count,
                            const std::string& source, const std::string& camera) {
  const toml::node* node = table.get(key);
  if (!node) ThrowInput("{}: camera '{}': missing key '{}'", Where(source, table), camera, key);
  const toml::array* array = node->as_array();
  if (!array || array->size() != count) {
    ThrowInput("{}: camera '{}': '{}' must be an array of {} numbers", Where(source, *node), camera,
               key, count);
  }
  std::vector<double> values;
  for (const auto& element : *array) {
    if (!element.is_number()) {
      ThrowInput("{}: camera '{}': '{}' has a non-number entry", Where(source, element), camera, key);
    }
    values.push_back(element.value<double>().value());
  }
  return values;
}

Eigen::Matrix3d RotationFromRodrigues(const Eigen::Vector3d& rvec) {
  const double angle = rvec.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rvec / angle).toRotationMatrix();
}

Eigen::Vector3d RodriguesFromRotation(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.angle() * aa.axis();
}

}  // namespace

Rig ParseAnipose(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    ThrowInput("{}:{}:{}: invalid TOML: {}", source, e.source().begin.line,
               e.source().begin.column, e.description());
  }
  if (const auto* version = root.at_path("metadata.aviary_format_version").node()) {
    const auto v = version->value_exact<int64_t>();
    if (!v || *v != kAniposeAviaryVersion) {
      ThrowInput("{}:{}: [metadata] aviary_format_version {} is not supported (this Aviary reads "
                 "version {})",
                 source, version->source().begin.line,
                 v ? std::to_string(*v) : std::string("(not an integer)"), kAniposeAviaryVersion);
    }
  }
  // Camera tables in the order of the number after "cam_" (anipose's own naming).
  std::map<long, std::pair<std::string, const toml::table*>> by_index;
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    if (name == "metadata") continue;
    const toml::table* table = node.as_table();
    const bool numbered = name.rfind("cam_", 0) == 0 && name.size() > 4 &&
                          std::all_of(name.begin() + 4, name.end(), ::isdigit);
    if (!table || !numbered) {
      ThrowInput("{}: unexpected top-level key '{}'; expected tables [cam_0], [cam_1], ... and "
                 "[metadata]",
                 Where(source, node), name);
    }
    by_index[std::stol(name.substr(4))] = {name, table};
  }
  if (by_index.empty()) ThrowInput("{}: no camera tables ([cam_0], [cam_1], ...)", source);

  const calib_internal::FieldNames fields{"size", "matrix", "distortions", "rotation",
                                          "translation"};
  std::vector<Camera> cameras;
  for (const auto& [index, entry] : by_index) {
    const auto& [key, table] = entry;
    calib_internal::RawCamera raw;
    raw.label = key;
    if (const toml::node* name = table->get("name")) {
      if (auto s = name->value_exact<std::string>()) {
        raw.name = *s;
      } else if (auto i = name->value_exact<int64_t>()) {
        raw.name = std::to_string(*i);
      } else {
        ThrowInput("{}: camera '{}': 'name' must be a string", Where(source, *name), key);
      }
    } else {
      raw.name = key;
    }
    raw.label = raw.name == key ? key : fmt::format("{} [{}]", raw.name, key);
    const auto size = Numbers(*table, "size", 2, source, key);
    raw.width = size[0];
    raw.height = size[1];
    const toml::node* matrix = table->get("matrix");
    if (!matrix) ThrowInput("{}: camera '{}': missing key 'matrix'", Where(source, *table), key);
    const toml::array* rows = matrix->as_array();
    if (!rows || rows->size() != 3) {
      ThrowInput("{}: camera '{}': 'matrix' must be 3 rows of 3 numbers", Where(source, *matrix), key);
    }
    Eigen::Matrix3d k;
    for (int r = 0; r < 3; ++r) {
      const toml::array* row = (*rows)[r].as_array();
      if (!row || row->size() != 3) {
        ThrowInput("{}: camera '{}': row {} of 'matrix' must have 3 numbers",
                   Where(source, (*rows)[r]), key, r);
      }
      for (int c = 0; c < 3; ++c) {
        if (!(*row)[c].is_number()) {
          ThrowInput("{}: camera '{}': 'matrix' has a non-number entry", Where(source, *row), key);
        }
        k(r, c) = (*row)[c].value<double>().value();
      }
    }
    if (k(0, 1) != 0.0 || k(1, 0) != 0.0 || k(2, 0) != 0.0 || k(2, 1) != 0.0 || k(2, 2) != 1.0) {
      ThrowInput("{}: camera '{}': 'matrix' must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no "
                 "skew)",
                 Where(source, *matrix), key);
    }
    raw.fx = k(0, 0);
    raw.fy = k(1, 1);
    raw.cx = k(0, 2);
    raw.cy = k(1, 2);
    const toml::node* dist = table->get("distortions");
    const std::size_t n_dist = dist && dist->as_array() && dist->as_array()->size() == 4 ? 4 : 5;
    const auto d = Numbers(*table, "distortions", n_dist, source, key);
    for (std::size_t i = 0; i < d.size(); ++i) raw.distortion[i] = d[i];
    const auto rvec = Numbers(*table, "rotation", 3, source, key);
    const Eigen::Vector3d r(rvec[0], rvec[1], rvec[2]);
    if (!r.allFinite()) {
      ThrowInput("{}: camera '{}': 'rotation' has a non-finite entry; expected a Rodrigues vector",
                 Where(source, *table->get("rotation")), key);
    }
    raw.rotation = RotationFromRodrigues(r);
    const auto t = Numbers(*table, "translation", 3, source, key);
    raw.translation = Eigen::Vector3d(t[0], t[1], t[2]);
    cameras.push_back(calib_internal::BuildCamera(raw, source, fields));
  }
  return Rig(std::move(cameras));
}

std::string FormatAnipose(const Rig& rig) {
  toml::table root;
  for (std::size_t i = 0; i < rig.size(); ++i) {
    const Camera& camera = rig.cameras()[i];
    const Intrinsics& in = camera.intrinsics();
    const Eigen::Vector3d rvec = RodriguesFromRotation(camera.cam_from_world().rotation);
    const Eigen::Vector3d& t = camera.cam_from_world().translation;
    toml::table cam;
    cam.insert("name", camera.name());
    cam.insert("size", toml::array{in.width, in.height});
    cam.insert("matrix", toml::array{toml::array{in.fx, 0.0, in.cx}, toml::array{0.0, in.fy, in.cy},
                                     toml::array{0.0, 0.0, 1.0}});
    toml::array distortions;
    for (double v : in.distortion) distortions.push_back(v);
    cam.insert("distortions", std::move(distortions));
    cam.insert("rotation", toml::array{rvec.x(), rvec.y(), rvec.z()});
    cam.insert("translation", toml::array{t.x(), t.y(), t.z()});
    root.insert(fmt::format("cam_{}", i), std::move(cam));
  }
  root.insert("metadata", toml::table{{"aviary_format_version", kAniposeAviaryVersion},
                                      {"units", "m"},
                                      {"written_by", fmt::format("aviary {}", kVersion)}});
  std::ostringstream out;
  out << root << "\n";
  return out.str();
}

}  // namespace aviary
