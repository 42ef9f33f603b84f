// `aviary simulate`: a whole simulated session written as a WILD dataset directory with its
// ground truth (docs/sim.md, docs/formats.md):
//   dataset.toml, calibration.toml [, calibration_noisy.toml], sequences.csv, songs.csv,
//   birds.csv, truth/trajectories.csv, truth/social.json, options.toml
//   [, recording/ and truth/instances/ unless no_render]
// All or nothing: everything is written into a temporary directory beside `out`, which is
// renamed to `out` only when complete.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "aviary/geometry/synthetic_rig.h"
#include "aviary/sim/behaviour.h"
#include "aviary/sim/external.h"
#include "aviary/sim/render.h"
#include "aviary/sim/scene.h"

namespace aviary {

struct CalibrationNoiseOptions {
  // Per camera: a rotation by an angle ~ N(0, rotation_deg) about a random axis, a shift of
  // the centre ~ N(0, translation_m) per axis, focal lengths scaled by 1 + N(0, focal_fraction).
  // All zero: no noisy calibration is written.
  double rotation_deg = 0;
  double translation_m = 0;
  double focal_fraction = 0;
};

struct SimulateOptions {
  long seed = 1;
  double duration_s = 60;
  int width = 960;  // render resolution; the intrinsics scale with it (fixed field of view)
  int height = 600;
  double horizontal_fov_deg = 48;
  double fps = 40;
  int birds = 15;
  int males = -1;  // -1: 40% of the birds (6 of 15, the paper's flock)
  bool no_render = false;
  // h264 (lossy, realistic, ~2 kB per frame) by default: FFV1 (lossless) is exact but the
  // sensor noise leaves it ~0.9 MB per 960x600 frame, 17 GB per simulated minute of 8 views.
  std::string codec = "h264";
  std::filesystem::path trajectories;  // external trajectories instead of the behaviour model
  ExternalTrajectoryOptions external;
  AviaryGeometryOptions geometry;
  BehaviourOptions behaviour;
  CalibrationNoiseOptions calibration_noise;
  RenderOptions render;
  int threads = 0;
  std::filesystem::path out;
};

struct SimulateSummary {
  long frames = 0;
  int birds = 0;
  long stationary_sequences = 0;
  long motion_sequences = 0;
  long songs = 0;
  bool rendered = false;
};

// Checks the options (InputError naming the option), then simulates and writes `out`.
// `effective_options_toml` is written as out/options.toml.
SimulateSummary RunSimulation(const SimulateOptions& options,
                              const std::string& effective_options_toml);

// The rig the simulator films with: the reference aviary's 8 cameras at this resolution.
Rig SimulatedRig(const SimulateOptions& options);

}  // namespace aviary
