// The simulator's renderer: turns the true 3D poses of the birds into the camera images that
// every later stage (background subtraction, CNN detection, reconstruction) is measured on,
// and into per-pixel instance maps that score detection. It is made hard in the ways the
// reference aviary is hard (docs/sim.md): a textured, wire-meshed background, birds of low
// contrast, cast shadows that move faster than perched birds, slow illumination drift, sensor
// noise, motion blur in flight, occlusion by perches, poles and other birds.
//
// Each view's static background (colour, depth, surface kind) is ray-cast once at
// construction; a frame then costs a copy of it plus work proportional to the area the birds
// and their shadows cover (each bird is rasterised in its projected bounding box only).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "aviary/geometry/rig.h"
#include "aviary/sim/scene.h"
#include "aviary/util/ids.h"

namespace aviary {

// Every effect has a switch and a strength; the defaults are the paper's conditions
// (docs/sim.md says why each default is what it is).
struct RenderOptions {
  // --- Background -------------------------------------------------------------------------
  // Procedural textures (gravel floor, scenery behind the wire mesh); off = flat colours.
  bool textures = true;
  double texture_contrast = 1.0;  // scales every texture's deviation from its mean colour
  // Wire mesh of the walls and ceiling, drawn with analytic anti-aliasing.
  bool wire_mesh = true;
  double mesh_spacing_m = 0.025;  // 1-inch mesh
  double mesh_wire_m = 0.002;
  double mesh_opacity = 0.7;
  // Background samples per pixel along each axis (precomputed once per view).
  int background_supersampling = 2;

  // --- Light ------------------------------------------------------------------------------
  // Sun direction (degrees; azimuth from +x towards +y) and its drift. The paper: "during
  // long periods of perching, shadows shifted more rapidly than the birds themselves".
  double sun_elevation_deg = 55.0;
  double sun_azimuth_deg = 30.0;
  double sun_azimuth_rate_deg_per_s = 0.25;
  double sun_elevation_wobble_deg = 4.0;  // slow oscillation of the elevation
  double sun_elevation_period_s = 97.0;
  double ambient = 0.55;  // sky light, a fraction of the albedo
  double diffuse = 0.55;  // direct sun at normal incidence

  // --- Cast shadows (birds, perches and poles onto the floor and walls) ----------------------
  bool shadows = true;
  double shadow_strength = 0.4;   // fraction of brightness removed in full shadow
  int shadow_softness_px = 3;     // box-blur width of the shadow edge (1 = hard)
  bool structure_shadows = true;  // perches and poles cast shadows too

  // --- Illumination drift: a global gain over minutes, each camera at its own phase --------
  bool illumination_drift = true;
  double drift_amplitude = 0.12;  // relative gain, slow component
  double drift_period_s = 300.0;
  double flicker_amplitude = 0.04;  // relative gain, faster component (passing clouds)
  double flicker_period_s = 23.0;

  // --- Sensor noise: Gaussian, independent per pixel and channel, seeded per frame ---------
  bool noise = true;
  double noise_sigma = 2.5;  // grey levels (8-bit); clipped at 4 sigma

  // --- Motion blur: average of sub-frame positions between the previous pose and this one --
  bool motion_blur = true;
  int blur_samples = 8;
  double shutter_fraction = 0.5;  // exposure as a fraction of the frame interval, ending at it
  double fps = 40.0;              // frame rate of the poses (sub-frame timing of wing beats)

  // --- Birds --------------------------------------------------------------------------------
  // Females' brown is pulled towards the floor's colour: 1 = a distinct brown, 0 = the
  // floor's own colour. The paper's females are "brown", its floor and perches brown too.
  bool camouflage_females = true;
  double female_contrast = 0.35;
  bool leg_bands = true;  // two coloured bands below the body, seen from some views only
  double band_radius_m = 0.005;
  bool wings = true;  // flapping wings in flight
  double wingbeat_hz = 18.0;
  double colour_jitter = 0.06;  // per-bird relative variation of the plumage albedo
  // A pixel belongs to a (blurred) bird in the instance map when the bird covers at least
  // this fraction of the exposure there.
  double instance_min_coverage = 0.5;

  // Throws InputError naming the first field out of range.
  void Check() const;
};

struct ViewBackground;  // render_background.h
struct BirdLook;        // render_birds.h

class Renderer {
 public:
  // Precomputes every view's background (in parallel). `birds[k]` is drawn from
  // `poses[k]`; at most 254 birds (instance ids are 8-bit). Throws InputError on bad options.
  Renderer(const Rig& rig, const AviaryScene& scene, const std::vector<BirdIdentity>& birds,
           const RenderOptions& options, std::uint64_t seed);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders camera `camera` at frame `frame` (time in seconds drives illumination/shadow drift).
  // `previous` is the poses at the frame before (for motion blur; may equal `poses`).
  // image: CV_8UC3 BGR of the camera's calibrated size; instances: CV_8UC1, 0 = no bird,
  // k+1 = bird k, occlusion-correct (the nearest surface wins; structures occlude birds).
  // Either output may be null. Thread-safe (const) and deterministic: the same (seed, camera,
  // frame, poses) give identical pixels. Throws InputError on poses of the wrong size or
  // with non-finite or coincident head and tail.
  void Render(camera_t camera, frame_t frame, double time_s, const FramePoses& poses,
              const FramePoses& previous, cv::Mat* image, cv::Mat* instances) const;

  const RenderOptions& options() const { return options_; }
  const Rig& rig() const { return rig_; }
  std::size_t bird_count() const { return birds_.size(); }

  // Unit vector along which sunlight travels (downwards) at `time_s`.
  Eigen::Vector3d LightDirection(double time_s) const;
  // Global gain of `camera` at `time_s` (1 without drift).
  double IlluminationGain(camera_t camera, double time_s) const;

 private:
  void RenderIsolated(camera_t camera, frame_t frame, double time_s, const FramePoses& poses,
                      const FramePoses& previous, cv::Mat* image, cv::Mat* instances) const;
  Rig rig_;
  AviaryScene scene_;
  std::vector<BirdIdentity> birds_;
  RenderOptions options_;
  std::uint64_t seed_;
  std::vector<std::unique_ptr<ViewBackground>> views_;
  std::vector<BirdLook> looks_;
  std::vector<double> camera_phase_;  // illumination drift phases, radians
  std::vector<std::int8_t> noise_pool_;
};

// Validates one frame's poses against the flock size; `what` names them in the message.
void CheckFramePoses(const FramePoses& poses, std::size_t birds, long frame, const char* what);

}  // namespace aviary
