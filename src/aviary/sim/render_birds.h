// Birds as shaded ellipsoids (body, head, beak, tail, wings in flight, leg bands) and their
// rasterisation into one view: each part is ray-cast only inside its projected bounding box,
// against the view's precomputed pixel rays and structure depth, with a per-pixel z-buffer
// shared by all birds, so the nearest surface wins.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "aviary/geometry/camera.h"
#include "aviary/sim/render.h"
#include "aviary/sim/render_background.h"
#include "aviary/sim/scene.h"

namespace aviary {

// How one bird looks: albedos (BGR, 0..255) resolved once from its identity and the options.
struct BirdLook {
  double body_length = 0.17;
  Eigen::Vector3d body, belly, head, tail, beak, wing;
  Eigen::Vector3d left_band, right_band;
  double gloss = 0;       // specular strength (males' plumage is glossy)
  double wing_phase = 0;  // radians, so that birds do not flap in step
};

// BGR albedo of a band colour name (blue, teal, green, pink, red, yellow); InputError else.
Eigen::Vector3d BandAlbedo(const std::string& colour);

BirdLook MakeBirdLook(const BirdIdentity& bird, const RenderOptions& options, std::uint64_t seed);

// One part: the points centre + axes * u for |u| <= 1 (the columns of `axes` are the
// semi-axis vectors, world frame).
struct Ellipsoid {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d albedo = Eigen::Vector3d::Zero();
  Eigen::Vector3d underside = Eigen::Vector3d::Zero();  // albedo where the normal faces down
  double gloss = 0;
  bool casts_shadow = true;
};

// The parts of a bird at `pose`; `time_s` sets the wing beat. Head and tail must differ.
std::vector<Ellipsoid> BirdParts(const BirdPose& pose, const BirdLook& look,
                                 const RenderOptions& options, double time_s);

// Lighting of the birds in one view, in that camera's frame.
struct BirdLighting {
  Eigen::Vector3f to_sun;  // unit, towards the sun
  Eigen::Vector3f up;      // world +z
  float ambient = 0, diffuse = 0;
};

// Per-call scratch space (reused across calls on the same thread).
struct BirdScratch {
  std::vector<float> zbuffer;  // frame-sized, nearest bird depth so far
  std::vector<float> sample_depth, sample_colour, coverage, colour_sum, depth_min;
};

// Draws one bird whose exposure is sampled at `samples` (each the bird's parts at one
// sub-frame instant; one sample = no blur) into `image` and, where it covers at least
// `min_coverage` of the exposure and is nearest, into `instances` (value `instance_id`).
// `scratch.zbuffer` must hold +inf (or nearer birds' depths) inside the bird's box.
void DrawBird(const Camera& camera, const ViewBackground& view, const BirdLighting& lighting,
              const std::vector<std::vector<Ellipsoid>>& samples, double min_coverage,
              std::uint8_t instance_id, BirdScratch& scratch, cv::Mat* image, cv::Mat* instances);

// Pixel box [x0, x1) x [y0, y1) that the parts cover in `camera`, clipped to the image;
// empty when they are all behind the camera or outside the image.
cv::Rect PartsBox(const Camera& camera, const std::vector<Ellipsoid>& parts);

}  // namespace aviary
