// The reconstruction stage on one core: the pointcloud method per frame-set (8 views,
// 960x600, 15 birds, the truth masks of a short simulated scene with the detector's pixel
// cap), the stereo baseline on the same frames, and DBSCAN alone on ~30,000 points.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <random>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "aviary/calib/calibration_io.h"
#include "aviary/reconstruct/dbscan.h"
#include "aviary/reconstruct/reconstructor.h"
#include "aviary/reconstruct/truth_detections.h"
#include "aviary/sim/simulate.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

struct Scene {
  Rig rig;
  std::vector<DetectionCamera> cameras;
  std::vector<DetectionFrame> frames;
  fs::path occluders;  // the scene's poles, perches and trays (removed at exit)
};

// 1 s of seed 3 at 960x600 (40 frame-sets), simulated once into a temporary directory.
const Scene& BenchScene() {
  static const Scene scene = [] {
    const fs::path dir = fs::temp_directory_path() / fmt::format("aviary-reconstruct-bench-{}", ::getpid());
    fs::remove_all(dir);
    fs::create_directories(dir);
    SimulateOptions o;
    o.seed = 3;
    o.duration_s = 1;
    o.codec = "ffv1";
    o.out = dir / "sim";
    RunSimulation(o, "");
    Scene s;
    s.rig = ReadCalibration(o.out / "calibration.toml");
    std::vector<std::string> names;
    for (const Camera& c : s.rig.cameras()) names.push_back(c.name());
    TruthDetections truth(o.out / "truth" / "instances", names, {});
    s.cameras = truth.cameras();
    DetectionFrame f;
    while (truth.Read(&f)) s.frames.push_back(f);
    s.occluders = fs::temp_directory_path() /
                  fmt::format("aviary-reconstruct-bench-{}-occluders.toml", ::getpid());
    fs::copy_file(o.out / "occluders.toml", s.occluders, fs::copy_options::overwrite_existing);
    static const fs::path remove_at_exit = s.occluders;
    std::atexit([] { fs::remove(remove_at_exit); });
    fs::remove_all(dir);
    return s;
  }();
  return scene;
}

// `set` changes the default options (threads 1) before the reconstructor is made.
void RunMethod(benchmark::State& state, ReconstructMethod method,
               const std::function<void(const Scene&, ReconstructOptions*)>& set = {}) {
  tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
  const Scene& scene = BenchScene();
  ReconstructOptions options;
  options.threads = 1;
  if (set) set(scene, &options);
  auto r = MakeReconstructor(method, scene.rig, scene.cameras, options);
  long frame = 0, candidates = 0, masks = 0;
  for (auto _ : state) {
    DetectionFrame f = scene.frames[frame % scene.frames.size()];
    f.frame = frame_t(frame++);
    for (const auto& v : f.views) masks += static_cast<long>(v.size());
    if (auto out = r->Push(f)) candidates += static_cast<long>(out->candidates.size());
  }
  state.counters["frame_sets/s"] = benchmark::Counter(static_cast<double>(frame), benchmark::Counter::kIsRate);
  state.counters["masks/frame_set"] = static_cast<double>(masks) / std::max<long>(frame, 1);
  state.counters["candidates/frame_set"] = static_cast<double>(candidates) / std::max<long>(frame, 1);
}

void WithOccluders(const Scene& scene, ReconstructOptions* o) {
  o->occluders = scene.occluders.string();
}

void BM_Pointcloud(benchmark::State& state) { RunMethod(state, ReconstructMethod::kPointcloud); }
void BM_Stereo(benchmark::State& state) { RunMethod(state, ReconstructMethod::kStereo); }
// The same without the mask rules (docs/reconstruct.md step 6): what they cost, as a ratio.
void BM_PointcloudNoMaskRules(benchmark::State& state) {
  RunMethod(state, ReconstructMethod::kPointcloud, [](const Scene&, ReconstructOptions* o) {
    o->pair_share = 0;
    o->mask_split_views = 0;
    o->mask_merge_distance = 0;
    o->min_own_views = 0;
    o->crossing_shared_views = 0;
    o->explained_views = 0;
  });
}
// The split of wide clusters as before 2026-12-21 (--split-shave): what the partition costs.
void BM_PointcloudShaved(benchmark::State& state) {
  RunMethod(state, ReconstructMethod::kPointcloud,
            [](const Scene&, ReconstructOptions* o) { o->split_shave = true; });
}
// With the scene's occluders (--occluders): the per-veto look-up, and the one-off ray casting
// when the reconstructor is made (outside the timed loop).
void BM_PointcloudOccluders(benchmark::State& state) {
  RunMethod(state, ReconstructMethod::kPointcloud, WithOccluders);
}
// With the occluders and --few-view-samples 48 (twice the pixels p for the mask pairs of
// birds that at most three views see).
void BM_PointcloudOccludersFewView(benchmark::State& state) {
  RunMethod(state, ReconstructMethod::kPointcloud, [](const Scene& scene, ReconstructOptions* o) {
    WithOccluders(scene, o);
    o->few_view_samples = 48;
  });
}
// With the occluders and --max-samples-per-mask 36 (1.5x the pixels p of every mask pair).
void BM_PointcloudOccluders36(benchmark::State& state) {
  RunMethod(state, ReconstructMethod::kPointcloud, [](const Scene& scene, ReconstructOptions* o) {
    WithOccluders(scene, o);
    o->max_samples_per_mask = 36;
  });
}
BENCHMARK(BM_Pointcloud)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PointcloudNoMaskRules)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PointcloudShaved)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PointcloudOccluders)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PointcloudOccludersFewView)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PointcloudOccluders36)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stereo)->Unit(benchmark::kMillisecond);

// 15 birds of 1,800 points (3 cm spread) and 3,000 uniform noise points: 30,000 points.
void BM_Dbscan30k(benchmark::State& state) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> x(0, 6), y(0, 2.4f), z(0, 2.4f);
  std::normal_distribution<float> spread(0, 0.03f);
  std::vector<Eigen::Vector3f> points;
  for (int b = 0; b < 15; ++b) {
    const Eigen::Vector3f c(x(rng), y(rng), z(rng));
    for (int k = 0; k < 1800; ++k) points.push_back(c + Eigen::Vector3f(spread(rng), spread(rng), spread(rng)));
  }
  for (int k = 0; k < 3000; ++k) points.emplace_back(x(rng), y(rng), z(rng));
  const DbscanOptions options = ReconstructOptions{}.dbscan;
  for (auto _ : state) benchmark::DoNotOptimize(Dbscan(points, options));
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_Dbscan30k)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aviary

BENCHMARK_MAIN();
