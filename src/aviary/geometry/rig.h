// A calibrated rig of N cameras sharing one world frame (metres). Cameras are addressed by
// camera_t (their index in the rig) or by name; names are unique.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "aviary/geometry/camera.h"
#include "aviary/util/ids.h"

namespace aviary {

class Rig {
 public:
  Rig() = default;
  // Throws InputError if two cameras share a name.
  explicit Rig(std::vector<Camera> cameras);

  std::size_t size() const { return cameras_.size(); }
  bool empty() const { return cameras_.empty(); }
  const Camera& camera(camera_t id) const { return cameras_.at(static_cast<std::size_t>(id.value())); }
  const std::vector<Camera>& cameras() const { return cameras_; }
  std::optional<camera_t> Find(const std::string& name) const;

  // The cameras that see a world point (in front, inside the image), in index order.
  std::vector<camera_t> CamerasSeeing(const Eigen::Vector3d& point_in_world) const;

 private:
  std::vector<Camera> cameras_;
};

}  // namespace aviary
