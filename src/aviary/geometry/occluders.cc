#include "aviary/geometry/occluders.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <fmt/format.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/toml_file.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

constexpr double kNoHit = std::numeric_limits<double>::infinity();

Eigen::Vector3d ReadPoint(const toml::table& table, const char* key, const std::string& where) {
  const auto* array = table[key].as_array();
  if (!array || array->size() != 3) {
    ThrowInput("{}: '{}' must be an array of 3 numbers", where, key);
  }
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) {
    const auto value = (*array)[k].value<double>();
    if (!(*array)[k].is_number() || !value || !std::isfinite(*value)) {
      ThrowInput("{}: '{}' must be an array of 3 finite numbers", where, key);
    }
    p[k] = *value;
  }
  return p;
}

// Smallest t > 0 where origin + t d (|d| = 1) enters the sphere (centre c, radius r).
double SphereEntry(const Eigen::Vector3d& origin, const Eigen::Vector3d& d,
                   const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d oc = origin - c;
  const double b = oc.dot(d), q = oc.squaredNorm() - r * r;
  if (q <= 0) return kNoHit;  // inside
  const double h = b * b - q;
  if (h < 0) return kNoHit;
  const double t = -b - std::sqrt(h);
  return t > 0 ? t : kNoHit;
}

// Entry of the ray into a capsule: the cylinder's side between the end planes, else one of
// the two end spheres (each tested whole: the nearer entry is the capsule's).
double CapsuleEntry(const Eigen::Vector3d& origin, const Eigen::Vector3d& d,
                    const OccluderCapsule& c, double r) {
  const Eigen::Vector3d axis = c.b - c.a;
  const double len2 = axis.squaredNorm();
  double best = std::min(SphereEntry(origin, d, c.a, r), SphereEntry(origin, d, c.b, r));
  if (len2 <= 0) return best;
  // Distance to the axis line squared: |w - (w.u) u|^2 with u the unit axis, w = o + t d - a.
  const double len = std::sqrt(len2);
  const Eigen::Vector3d u = axis / len;
  const Eigen::Vector3d w = origin - c.a;
  const double du = d.dot(u), wu = w.dot(u);
  const double A = 1 - du * du;         // |d - (d.u) u|^2
  const double B = d.dot(w) - du * wu;  // (d - (d.u)u) . (w - (w.u)u)
  const double C = w.squaredNorm() - wu * wu - r * r;
  if (C <= 0) {
    // The origin is within r of the axis line: inside the capsule when between the ends.
    if (wu >= 0 && wu <= len) return kNoHit;
  }
  if (A > 1e-12) {
    const double h = B * B - A * C;
    if (h >= 0) {
      const double t = (-B - std::sqrt(h)) / A;
      const double along = wu + t * du;
      if (t > 0 && along >= 0 && along <= len) {
        best = std::min(best, t);
      }
    }
  }
  return best;
}

// Entry of the ray into an axis-aligned box (slabs); no hit from inside.
double BoxEntry(const Eigen::Vector3d& origin, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                const Eigen::Vector3d& hi) {
  double enter = -kNoHit, leave = kNoHit;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0) {
      if (origin[k] < lo[k] || origin[k] > hi[k]) return kNoHit;
      continue;
    }
    double t0 = (lo[k] - origin[k]) / d[k], t1 = (hi[k] - origin[k]) / d[k];
    if (t0 > t1) std::swap(t0, t1);
    enter = std::max(enter, t0);
    leave = std::min(leave, t1);
  }
  if (enter > leave || enter <= 0) return kNoHit;  // missed, or the origin is inside
  return enter;
}

}  // namespace

Occluders ReadOccluders(const fs::path& path) {
  if (!fs::exists(path)) ThrowInput("{}: occluders file does not exist", path.string());
  const toml::table root = ReadTomlFile(path);
  Occluders occluders;
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    if (name != "capsule" && name != "box") {
      ThrowInput("{}: unknown entry '{}' (an occluders file has [[capsule]] and [[box]] tables)",
                 path.string(), name);
    }
    const auto* array = node.as_array();
    if (!array) {
      ThrowInput("{}: '{}' must be an array of tables ([[{}]])", path.string(), name, name);
    }
    int index = 0;
    for (const auto& entry : *array) {
      const std::string where = fmt::format("{}: [[{}]] #{}", path.string(), name, index++);
      const auto* table = entry.as_table();
      if (!table) ThrowInput("{}: not a table", where);
      if (name == "capsule") {
        OccluderCapsule c;
        c.a = ReadPoint(*table, "a", where);
        c.b = ReadPoint(*table, "b", where);
        const auto radius = (*table)["radius"].value<double>();
        if (!(*table)["radius"].is_number() || !radius || !std::isfinite(*radius) || *radius <= 0) {
          ThrowInput("{}: 'radius' must be a positive number (m)", where);
        }
        c.radius = *radius;
        occluders.capsules.push_back(c);
      } else {
        OccluderBox b;
        b.min = ReadPoint(*table, "min", where);
        b.max = ReadPoint(*table, "max", where);
        if ((b.min.array() > b.max.array()).any()) {
          ThrowInput("{}: 'min' must not exceed 'max' on any axis", where);
        }
        occluders.boxes.push_back(b);
      }
    }
  }
  return occluders;
}

void WriteOccluders(const fs::path& path, const Occluders& occluders) {
  AtomicFile file(path);
  auto& out = file.stream();
  out << "# Occluders: the aviary's fixed structures, world metres (docs/formats.md)\n";
  auto point = [](const Eigen::Vector3d& p) {
    return fmt::format("[{:.17g}, {:.17g}, {:.17g}]", p.x(), p.y(), p.z());
  };
  for (const auto& c : occluders.capsules) {
    out << fmt::format("\n[[capsule]]\na = {}\nb = {}\nradius = {:.17g}\n", point(c.a), point(c.b),
                       c.radius);
  }
  for (const auto& b : occluders.boxes) {
    out << fmt::format("\n[[box]]\nmin = {}\nmax = {}\n", point(b.min), point(b.max));
  }
  file.Commit();
}

bool NearOccluder(const Occluders& occluders, const Eigen::Vector3d& point, double margin) {
  for (const auto& c : occluders.capsules) {
    const Eigen::Vector3d ab = c.b - c.a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0 ? std::clamp((point - c.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    if ((point - (c.a + s * ab)).norm() <= c.radius + margin) return true;
  }
  for (const auto& b : occluders.boxes) {
    if ((point.array() >= b.min.array() - margin).all() &&
        (point.array() <= b.max.array() + margin).all()) {
      return true;
    }
  }
  return false;
}

double FirstOccluderHit(const Occluders& occluders, const Eigen::Vector3d& origin,
                        const Eigen::Vector3d& direction, double margin) {
  double best = kNoHit;
  for (const auto& c : occluders.capsules) {
    best = std::min(best, CapsuleEntry(origin, direction, c, c.radius + margin));
  }
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(margin);
  for (const auto& b : occluders.boxes) {
    best = std::min(best, BoxEntry(origin, direction, b.min - grow, b.max + grow));
  }
  return best;
}

}  // namespace aviary
