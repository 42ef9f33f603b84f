// Synthetic camera rigs for tests and the simulator: cameras at the corners of a box (the
// aviary) looking into it, with a chosen resolution, field of view and distortion.
#pragma once

#include <array>

#include <Eigen/Core>

#include "aviary/geometry/rig.h"

namespace aviary {

struct BoxRigOptions {
  Eigen::Vector3d box_size{6.0, 2.4, 2.4};  // metres: length (x), width (y), height (z)
  int width = 1920;                         // image size, pixels
  int height = 1200;
  double horizontal_fov_deg = 48.0;  // the reference cameras: 31 x 48 degrees
  // Cameras sit this far inside each corner (metres).
  double corner_inset = 0.05;
  // Top cameras aim at this height above the floor, bottom cameras at `bottom_target_z`,
  // both at the box's centre in x and y offset towards the far end by `target_offset_x`.
  double top_target_z = 1.2;
  double bottom_target_z = 0.6;
  double target_offset_x = 1.2;
  bool bottom_cameras = true;              // 8 cameras (4 top + 4 bottom) or only the 4 top ones
  std::array<double, 5> distortion{};      // same plumb_bob coefficients for every camera
};

// Cameras named "cam0".."cam7": 0-3 at the top corners, 4-7 at the bottom corners, in the
// order (x=0,y=0), (x=L,y=0), (x=L,y=W), (x=0,y=W).
Rig MakeBoxRig(const BoxRigOptions& options = {});

}  // namespace aviary
