#include "aviary/sim/render.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "aviary/sim/render_background.h"
#include "aviary/sim/render_birds.h"
#include "aviary/sim/render_shadows.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

constexpr double kDegree = std::numbers::pi / 180;
constexpr std::size_t kNoisePoolBase = std::size_t{1} << 20;
constexpr int kMaxBirds = 254;

std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double Uniform(std::uint64_t h) {
  return (static_cast<double>(h >> 11) + 0.5) / 9007199254740992.0;
}

// Gaussian noise values (grey levels, clipped at 4 sigma), drawn by Box-Muller from our own
// generator so that the pool is the same with every standard library.
std::vector<std::int8_t> MakeNoisePool(std::size_t size, double sigma, std::uint64_t seed) {
  std::vector<std::int8_t> pool(size);
  const double limit = std::min(127.0, std::round(4 * sigma));
  std::uint64_t state = Mix(seed ^ 0x6e6f697365ULL);
  for (std::size_t i = 0; i < size; i += 2) {
    const double u1 = Uniform(state = Mix(state)), u2 = Uniform(state = Mix(state));
    const double r = std::sqrt(-2 * std::log(u1)) * sigma;
    const double a = 2 * std::numbers::pi * u2;
    pool[i] = static_cast<std::int8_t>(std::clamp(std::round(r * std::cos(a)), -limit, limit));
    if (i + 1 < size) {
      pool[i + 1] =
          static_cast<std::int8_t>(std::clamp(std::round(r * std::sin(a)), -limit, limit));
    }
  }
  return pool;
}

BirdPose Lerp(const BirdPose& a, const BirdPose& b, double u) {
  BirdPose p = b;
  p.head = a.head + u * (b.head - a.head);
  p.tail = a.tail + u * (b.tail - a.tail);
  return p;
}

// out = clamp(in * gain + noise): one pass over the frame, written for auto-vectorisation.
// `noise` holds at least rows * cols * 3 values (or is null).
void ApplyGainAndNoise(cv::Mat* image, double gain, const std::int8_t* noise) {
  const int g = static_cast<int>(std::lround(gain * 256));
  const std::size_t n = static_cast<std::size_t>(image->cols) * 3;
  for (int y = 0; y < image->rows; ++y) {
    std::uint8_t* p = image->ptr<std::uint8_t>(y);
    if (noise) {
      const std::int8_t* q = noise + n * y;
      for (std::size_t i = 0; i < n; ++i) {
        const int v = ((p[i] * g + 128) >> 8) + q[i];
        p[i] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
      }
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        p[i] = static_cast<std::uint8_t>(std::min((p[i] * g + 128) >> 8, 255));
      }
    }
  }
}

struct RenderScratch {
  BirdScratch birds;
  cv::Mat shadow_mask;
};

}  // namespace

void RenderOptions::Check() const {
  auto require = [](bool ok, const char* field, const char* expected, double value) {
    if (!ok) ThrowInput("render option '{}' = {} is invalid: expected {}", field, value, expected);
  };
  require(texture_contrast >= 0 && texture_contrast <= 4, "texture_contrast", "0..4",
          texture_contrast);
  require(mesh_spacing_m > 0 && mesh_spacing_m < 1, "mesh_spacing_m", "0..1 m", mesh_spacing_m);
  require(mesh_wire_m > 0 && mesh_wire_m < mesh_spacing_m, "mesh_wire_m",
          "> 0 and < mesh_spacing_m", mesh_wire_m);
  require(mesh_opacity >= 0 && mesh_opacity <= 1, "mesh_opacity", "0..1", mesh_opacity);
  require(background_supersampling >= 1 && background_supersampling <= 4,
          "background_supersampling", "1..4", background_supersampling);
  require(sun_elevation_deg >= 10 && sun_elevation_deg <= 90, "sun_elevation_deg", "10..90",
          sun_elevation_deg);
  require(std::isfinite(sun_azimuth_deg), "sun_azimuth_deg", "a finite angle", sun_azimuth_deg);
  require(std::isfinite(sun_azimuth_rate_deg_per_s), "sun_azimuth_rate_deg_per_s", "a finite rate",
          sun_azimuth_rate_deg_per_s);
  require(sun_elevation_wobble_deg >= 0 && sun_elevation_deg - sun_elevation_wobble_deg >= 10 &&
              sun_elevation_deg + sun_elevation_wobble_deg <= 90,
          "sun_elevation_wobble_deg", "an elevation staying within 10..90",
          sun_elevation_wobble_deg);
  require(sun_elevation_period_s > 0, "sun_elevation_period_s", "> 0", sun_elevation_period_s);
  require(ambient >= 0 && ambient <= 2, "ambient", "0..2", ambient);
  require(diffuse >= 0 && diffuse <= 2, "diffuse", "0..2", diffuse);
  require(shadow_strength >= 0 && shadow_strength <= 1, "shadow_strength", "0..1", shadow_strength);
  require(shadow_softness_px >= 1 && shadow_softness_px <= 31, "shadow_softness_px", "1..31",
          shadow_softness_px);
  require(
      drift_amplitude >= 0 && flicker_amplitude >= 0 && drift_amplitude + flicker_amplitude < 0.9,
      "drift_amplitude", "amplitudes >= 0 summing below 0.9", drift_amplitude);
  require(drift_period_s > 0, "drift_period_s", "> 0", drift_period_s);
  require(flicker_period_s > 0, "flicker_period_s", "> 0", flicker_period_s);
  require(noise_sigma >= 0 && noise_sigma <= 30, "noise_sigma", "0..30 grey levels", noise_sigma);
  require(blur_samples >= 1 && blur_samples <= 64, "blur_samples", "1..64", blur_samples);
  require(shutter_fraction > 0 && shutter_fraction <= 1, "shutter_fraction", "(0, 1]",
          shutter_fraction);
  require(fps > 0 && std::isfinite(fps), "fps", "> 0", fps);
  require(female_contrast >= 0 && female_contrast <= 1, "female_contrast", "0..1", female_contrast);
  require(band_radius_m > 0 && band_radius_m < 0.05, "band_radius_m", "0..0.05 m", band_radius_m);
  require(wingbeat_hz >= 0 && wingbeat_hz < 100, "wingbeat_hz", "0..100", wingbeat_hz);
  require(colour_jitter >= 0 && colour_jitter < 0.5, "colour_jitter", "0..0.5", colour_jitter);
  require(instance_min_coverage > 0 && instance_min_coverage <= 1, "instance_min_coverage",
          "(0, 1]", instance_min_coverage);
}

void CheckFramePoses(const FramePoses& poses, std::size_t birds, long frame, const char* what) {
  if (poses.size() != birds) {
    ThrowInput("frame {}: {} has {} birds, but the flock has {}", frame, what, poses.size(), birds);
  }
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const BirdPose& p = poses[k];
    if (!p.present) continue;  // not in the scene at this frame (external trajectories)
    if (!p.head.allFinite() || !p.tail.allFinite()) {
      ThrowInput("frame {}: {} of bird {} is not finite (head {} {} {}, tail {} {} {})", frame,
                 what, k, p.head.x(), p.head.y(), p.head.z(), p.tail.x(), p.tail.y(), p.tail.z());
    }
    if ((p.head - p.tail).norm() < 1e-6) {
      ThrowInput("frame {}: {} of bird {}: head and tail coincide at ({}, {}, {})", frame, what, k,
                 p.head.x(), p.head.y(), p.head.z());
    }
  }
}

Renderer::Renderer(const Rig& rig, const AviaryScene& scene, const std::vector<BirdIdentity>& birds,
                   const RenderOptions& options, std::uint64_t seed)
    : rig_(rig), scene_(scene), birds_(birds), options_(options), seed_(seed) {
  options_.Check();
  if (rig_.empty()) ThrowInput("renderer: the rig has no cameras");
  if (birds_.size() > static_cast<std::size_t>(kMaxBirds)) {
    ThrowInput("renderer: {} birds, but instance maps hold at most {}", birds_.size(), kMaxBirds);
  }
  std::size_t largest = 0;
  for (const Camera& camera : rig_.cameras()) {
    if (camera.width() <= 0 || camera.height() <= 0) {
      ThrowInput("renderer: camera '{}' has no image size ({}x{})", camera.name(), camera.width(),
                 camera.height());
    }
    largest = std::max(largest, static_cast<std::size_t>(camera.width()) * camera.height() * 3);
  }
  for (const BirdIdentity& bird : birds_) looks_.push_back(MakeBirdLook(bird, options_, seed_));
  views_.resize(rig_.size());
  const Eigen::Vector3d to_sun = -LightDirection(0);
  // Views one after the other, each row-parallel inside: same bytes at any thread count.
  for (std::size_t c = 0; c < rig_.size(); ++c) {
    views_[c] = std::make_unique<ViewBackground>(
        MakeViewBackground(rig_.cameras()[c], scene_, options_, to_sun, seed_));
  }
  for (std::size_t c = 0; c < rig_.size(); ++c) {
    camera_phase_.push_back(2 * std::numbers::pi * Uniform(Mix(seed_ ^ Mix(c + 101))));
  }
  if (options_.noise && options_.noise_sigma > 0) {
    noise_pool_ = MakeNoisePool(kNoisePoolBase + largest, options_.noise_sigma, seed_);
  }
}

Renderer::~Renderer() = default;

Eigen::Vector3d Renderer::LightDirection(double time_s) const {
  const double elevation =
      (options_.sun_elevation_deg +
       options_.sun_elevation_wobble_deg *
           std::sin(2 * std::numbers::pi * time_s / options_.sun_elevation_period_s)) *
      kDegree;
  const double azimuth =
      (options_.sun_azimuth_deg + options_.sun_azimuth_rate_deg_per_s * time_s) * kDegree;
  return -Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                          std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
}

double Renderer::IlluminationGain(camera_t camera, double time_s) const {
  if (!options_.illumination_drift) return 1.0;
  const double phase = camera_phase_.at(static_cast<std::size_t>(camera.value()));
  return 1.0 +
         options_.drift_amplitude *
             std::sin(2 * std::numbers::pi * time_s / options_.drift_period_s + phase) +
         options_.flicker_amplitude *
             std::sin(2 * std::numbers::pi * time_s / options_.flicker_period_s + 2.3 * phase);
}

void Renderer::Render(camera_t camera, frame_t frame, double time_s, const FramePoses& poses,
                      const FramePoses& previous, cv::Mat* image, cv::Mat* instances) const {
  // The body uses a thread_local scratch, and OpenCV (built on TBB here) may run parallel
  // loops inside it (cv::blur of the shadow mask). Isolation keeps a thread that waits for
  // such a loop to the loop's own tasks, so it cannot start another frame's Render of the
  // caller's pipeline and overwrite this call's scratch half-way (TBB's documented hazard of
  // thread_local state across nested parallelism). Defensive: RenderConcurrency (render_test.cc)
  // passes with and without it on Debian 12's OpenCV.
  tbb::this_task_arena::isolate(
      [&] { RenderIsolated(camera, frame, time_s, poses, previous, image, instances); });
}

void Renderer::RenderIsolated(camera_t camera, frame_t frame, double time_s,
                              const FramePoses& poses, const FramePoses& previous,
                              cv::Mat* image, cv::Mat* instances) const {
  if (camera.value() < 0 || static_cast<std::size_t>(camera.value()) >= rig_.size()) {
    ThrowInput("render: camera {} is not in the rig (0..{})", camera.value(), rig_.size() - 1);
  }
  if (!std::isfinite(time_s)) ThrowInput("render: frame {}: time is not finite", frame.value());
  CheckFramePoses(poses, birds_.size(), frame.value(), "poses");
  CheckFramePoses(previous, birds_.size(), frame.value(), "previous poses");
  const Camera& cam = rig_.camera(camera);
  const ViewBackground& view = *views_[static_cast<std::size_t>(camera.value())];
  thread_local RenderScratch scratch;

  // Each bird's exposure: sub-frame instants ending at the frame time when it moves.
  std::vector<std::vector<std::vector<Ellipsoid>>> exposures(birds_.size());
  std::vector<double> depth(birds_.size());
  const double interval = 1.0 / options_.fps;
  for (std::size_t k = 0; k < birds_.size(); ++k) {
    depth[k] = 0;
    if (!poses[k].present) continue;  // drawn nowhere; its exposure stays empty
    // A bird entering the scene has no previous pose to blur from.
    const BirdPose& before = previous[k].present ? previous[k] : poses[k];
    const bool moved = (poses[k].head - before.head).norm() > 1e-5 ||
                       (poses[k].tail - before.tail).norm() > 1e-5;
    const bool flapping = options_.wings && poses[k].state == BirdState::kFlying;
    const int n = options_.motion_blur && (moved || flapping) ? options_.blur_samples : 1;
    for (int s = 0; s < n; ++s) {
      const double back = n == 1 ? 0.0 : options_.shutter_fraction * (n - 1 - s) / (n - 1);
      exposures[k].push_back(BirdParts(Lerp(before, poses[k], 1 - back), looks_[k], options_,
                                       time_s - back * interval));
    }
    depth[k] = cam.Depth(0.5 * (poses[k].head + poses[k].tail));
  }

  if (image) {
    view.colour.copyTo(*image);
    if (options_.shadows) {
      std::vector<Ellipsoid> casters;
      for (const auto& exposure : exposures) {
        if (exposure.empty()) continue;
        casters.insert(casters.end(), exposure.back().begin(), exposure.back().end());
      }
      if (scratch.shadow_mask.rows != view.height || scratch.shadow_mask.cols != view.width) {
        scratch.shadow_mask = cv::Mat::zeros(view.height, view.width, CV_8UC1);
      }
      DrawShadows(cam, view, scene_, casters, LightDirection(time_s), options_,
                  &scratch.shadow_mask, image);
    }
  }
  if (instances) instances->create(view.height, view.width, CV_8UC1), instances->setTo(0);

  // Far to near, so that a partly transparent (blurred) bird is composited over what lies
  // behind it; the z-buffer makes opaque overlaps exact in any order.
  std::vector<std::size_t> order(birds_.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return depth[a] > depth[b]; });
  const Rigid3& cam_from_world = cam.cam_from_world();
  BirdLighting lighting;
  lighting.to_sun = (cam_from_world.rotation * -LightDirection(time_s)).cast<float>();
  lighting.up = (cam_from_world.rotation * Eigen::Vector3d::UnitZ()).cast<float>();
  lighting.ambient = static_cast<float>(options_.ambient);
  lighting.diffuse = static_cast<float>(options_.diffuse);
  scratch.birds.zbuffer.assign(static_cast<std::size_t>(view.width) * view.height,
                               std::numeric_limits<float>::infinity());
  for (const std::size_t k : order) {
    if (exposures[k].empty()) continue;
    DrawBird(cam, view, lighting, exposures[k], options_.instance_min_coverage,
             static_cast<std::uint8_t>(k + 1), scratch.birds, image, instances);
  }

  if (image) {
    const std::int8_t* noise = nullptr;
    if (!noise_pool_.empty()) {
      const std::uint64_t h = Mix(seed_ ^ Mix(static_cast<std::uint64_t>(camera.value()) * 7919 +
                                              Mix(static_cast<std::uint64_t>(frame.value()))));
      noise = noise_pool_.data() + h % kNoisePoolBase;
    }
    ApplyGainAndNoise(image, IlluminationGain(camera, time_s), noise);
  }
}

}  // namespace aviary
