#include "aviary/geometry/synthetic_rig.h"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace aviary {

Rig MakeBoxRig(const BoxRigOptions& options) {
  const Eigen::Vector3d& size = options.box_size;
  const double inset = options.corner_inset;
  const std::array<Eigen::Vector2d, 4> corners = {
      Eigen::Vector2d(inset, inset), Eigen::Vector2d(size.x() - inset, inset),
      Eigen::Vector2d(size.x() - inset, size.y() - inset),
      Eigen::Vector2d(inset, size.y() - inset)};
  Intrinsics intrinsics;
  intrinsics.width = options.width;
  intrinsics.height = options.height;
  intrinsics.fx = intrinsics.fy =
      (options.width / 2.0) / std::tan(options.horizontal_fov_deg / 2 * std::numbers::pi / 180);
  intrinsics.cx = (options.width - 1) / 2.0;
  intrinsics.cy = (options.height - 1) / 2.0;
  intrinsics.distortion = options.distortion;

  std::vector<Camera> cameras;
  const int levels = options.bottom_cameras ? 2 : 1;
  for (int level = 0; level < levels; ++level) {
    const double z = level == 0 ? size.z() - inset : inset;
    const double target_z = level == 0 ? options.top_target_z : options.bottom_target_z;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d centre(corners[c].x(), corners[c].y(), z);
      // Aim past the centre, towards the far end of the aviary, so the far half is covered.
      const double toward = corners[c].x() < size.x() / 2 ? 1.0 : -1.0;
      const Eigen::Vector3d target(size.x() / 2 + toward * options.target_offset_x,
                                   size.y() / 2, target_z);
      cameras.emplace_back(fmt::format("cam{}", level * 4 + c), intrinsics,
                           CamFromWorldLookingAt(centre, target));
    }
  }
  return Rig(std::move(cameras));
}

}  // namespace aviary
