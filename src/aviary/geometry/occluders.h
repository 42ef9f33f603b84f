// The fixed structures of an aviary that hide birds from some cameras: poles, perches, food
// trays (capsules and boxes in world metres), read from an occluders file (docs/formats.md,
// "Occluders"). The pointcloud reconstruction lets a camera whose line of sight to a point
// passes through one of them abstain instead of vetoing the point (docs/reconstruct.md,
// "Occluders"). Hand-written: a ray against a capsule or a box is a few lines of algebra
// that no library here offers on its own (OpenCV and Eigen have no ray casting).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <vector>

namespace aviary {

// A cylinder of `radius` around the segment a-b, with round ends (a capsule: for a pole or a
// perch the ends matter by less than the radius).
struct OccluderCapsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0;
};

struct OccluderBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

struct Occluders {
  std::vector<OccluderCapsule> capsules;
  std::vector<OccluderBox> boxes;
  bool empty() const { return capsules.empty() && boxes.empty(); }
  std::size_t size() const { return capsules.size() + boxes.size(); }
};

// InputError naming the file (and the entry) when it is missing, not TOML, has an entry with
// a missing, non-numeric or non-finite field, a radius <= 0, a box with min > max, or a
// table other than [[capsule]] and [[box]].
Occluders ReadOccluders(const std::filesystem::path& path);
// Written atomically; ReadOccluders gives back the same values.
void WriteOccluders(const std::filesystem::path& path, const Occluders& occluders);

// Whether `point` lies within `margin` of an occluder (inside one grown by margin).
bool NearOccluder(const Occluders& occluders, const Eigen::Vector3d& point, double margin = 0);

// Distance along the ray origin + t * direction (unit direction), t > 0, to where it first
// enters an occluder grown by `margin` (capsule radius + margin, box sides +- margin);
// +infinity when it meets none. An origin inside a grown occluder is not occluded by it.
double FirstOccluderHit(const Occluders& occluders, const Eigen::Vector3d& origin,
                        const Eigen::Vector3d& direction, double margin = 0);

}  // namespace aviary
