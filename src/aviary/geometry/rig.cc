#include "aviary/geometry/rig.h"

#include <set>

#include "aviary/util/error.h"

namespace aviary {

Rig::Rig(std::vector<Camera> cameras) : cameras_(std::move(cameras)) {
  std::set<std::string> names;
  for (const auto& camera : cameras_) {
    if (!names.insert(camera.name()).second) {
      ThrowInput("duplicate camera name '{}': camera names must be unique", camera.name());
    }
  }
}

std::optional<camera_t> Rig::Find(const std::string& name) const {
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    if (cameras_[i].name() == name) return camera_t(static_cast<camera_t::value_type>(i));
  }
  return std::nullopt;
}

std::vector<camera_t> Rig::CamerasSeeing(const Eigen::Vector3d& point_in_world) const {
  std::vector<camera_t> seeing;
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    if (cameras_[i].Sees(point_in_world)) seeing.emplace_back(static_cast<camera_t::value_type>(i));
  }
  return seeing;
}

}  // namespace aviary
