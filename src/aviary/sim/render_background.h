// The static part of one simulated view, ray-cast once per camera: the lit, textured aviary
// (floor, wire-mesh walls with the scenery behind them, covered ceiling, perches, poles,
// trays), the depth of the nearest structure at every pixel (structures occlude birds), the
// kind of surface seen there (shadows fall on the floor and walls only) and each pixel's
// viewing ray, so that per-frame rasterisation needs no undistortion.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "aviary/geometry/camera.h"
#include "aviary/sim/render.h"
#include "aviary/sim/scene.h"

namespace aviary {

enum class Surface : std::uint8_t {
  kNone = 0,  // no ray (outside the distortion model's valid region)
  kFloor,
  kCeiling,
  kWallX0,  // x = 0
  kWallX1,  // x = length
  kWallY0,  // y = 0
  kWallY1,  // y = width
  kPerch,
  kPole,
  kTray,
};

struct ViewBackground {
  int width = 0, height = 0;
  cv::Mat colour;            // CV_8UC3 BGR, lit, before illumination drift and noise
  std::vector<float> depth;  // z-depth (camera frame, metres) of the nearest structure
  std::vector<Surface> surface;
  // Normalized (undistorted) coordinates x/z, y/z of each pixel centre's ray; NaN where the
  // pixel has no ray. A camera-frame point t * (x, y, 1) lies on the ray at z-depth t.
  std::vector<float> ray_x, ray_y;
};

// Albedo (BGR, 0..255) of the floor's gravel averaged over its texture; females are
// camouflaged against it.
Eigen::Vector3d FloorMeanAlbedo();

// `to_sun`: unit vector towards the sun used for the static shading. Deterministic in `seed`.
ViewBackground MakeViewBackground(const Camera& camera, const AviaryScene& scene,
                                  const RenderOptions& options, const Eigen::Vector3d& to_sun,
                                  std::uint64_t seed);

}  // namespace aviary
