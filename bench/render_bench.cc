// Renderer throughput, single-threaded: view-frames per second of the reference 8-camera rig
// with 15 birds (a few in flight, the rest perched on the central perches), at 480x300 and
// 960x600; and FFV1 encoding of such frames through OpenCV's VideoWriter, measured apart
// from rendering (the encoder's frames are rendered once, before the timed loop).
#include <filesystem>
#include <map>
#include <numbers>
#include <random>

#include <benchmark/benchmark.h>
#include <opencv2/videoio.hpp>
#include <tbb/global_control.h>

#include "aviary/geometry/synthetic_rig.h"
#include "aviary/sim/render.h"

namespace aviary {
namespace {

constexpr int kBirds = 15;
constexpr int kFlying = 3;

struct Setup {
  Rig rig;
  AviaryScene scene = MakeReferenceAviary();
  std::vector<BirdIdentity> flock = MakeFlock(kBirds, 6, 1);
  std::vector<FramePoses> poses;  // a short loop of frames
  std::unique_ptr<Renderer> renderer;
};

// Perched birds sit on the central perches; flying birds cross the aviary at 6 m/s.
FramePoses PosesAt(const AviaryScene& scene, const std::vector<BirdIdentity>& flock, int frame) {
  FramePoses poses;
  for (int k = 0; k < kBirds; ++k) {
    BirdPose pose;
    const double length = flock[static_cast<std::size_t>(k)].body_length;
    if (k < kFlying) {
      const double x = 0.5 + std::fmod(0.15 * frame + 1.7 * k, 5.0);
      pose.head = {x, 0.6 + 0.5 * k, 1.3 + 0.2 * std::sin(frame * 0.2)};
      pose.tail = pose.head - Eigen::Vector3d(length, 0, 0.02);
      pose.state = BirdState::kFlying;
    } else {
      const Perch& perch = scene.perches[static_cast<std::size_t>(k) % scene.perches.size()];
      const double heading = 0.7 * k;
      pose.head = perch.bar.a + 0.5 * (perch.bar.b - perch.bar.a) + Eigen::Vector3d(0, 0, 0.08);
      pose.tail = pose.head + length * Eigen::Vector3d(-0.92 * std::cos(heading),
                                                       -0.92 * std::sin(heading), -0.39);
    }
    poses.push_back(pose);
  }
  return poses;
}

Setup& SetupFor(int width) {
  static std::map<int, std::unique_ptr<Setup>> setups;
  auto& s = setups[width];
  if (!s) {
    s = std::make_unique<Setup>();
    BoxRigOptions options;
    options.width = width;
    options.height = width * 5 / 8;
    s->rig = MakeBoxRig(options);
    for (int f = 0; f < 41; ++f) s->poses.push_back(PosesAt(s->scene, s->flock, f));
    s->renderer = std::make_unique<Renderer>(s->rig, s->scene, s->flock, RenderOptions{}, 3);
  }
  return *s;
}

void BM_RenderViewFrame(benchmark::State& state) {
  Setup& s = SetupFor(static_cast<int>(state.range(0)));
  cv::Mat image, ids;
  long i = 0;
  for (auto _ : state) {
    const int f = 1 + static_cast<int>(i % 40);
    const auto camera = camera_t(i % static_cast<long>(s.rig.size()));
    s.renderer->Render(camera, frame_t(f), f / 40.0, s.poses[f], s.poses[f - 1], &image, &ids);
    benchmark::DoNotOptimize(image.data);
    ++i;
  }
  state.counters["view_frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderViewFrame)->Arg(480)->Arg(960)->Unit(benchmark::kMillisecond);

void BM_EncodeFfv1(benchmark::State& state) {
  Setup& s = SetupFor(static_cast<int>(state.range(0)));
  std::vector<cv::Mat> frames;
  for (int f = 1; f <= 40; ++f) {
    cv::Mat image;
    s.renderer->Render(camera_t(0), frame_t(f), f / 40.0, s.poses[f], s.poses[f - 1], &image,
                       nullptr);
    frames.push_back(image);
  }
  const auto path = std::filesystem::temp_directory_path() / "aviary_render_bench.mkv";
  long written = 0;
  for (auto _ : state) {
    cv::VideoWriter writer(path.string(), cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 40, frames[0].size(), true);
    for (const auto& frame : frames) writer.write(frame);
    writer.release();
    written += static_cast<long>(frames.size());
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(written), benchmark::Counter::kIsRate);
  state.counters["MB_per_frame"] =
      static_cast<double>(std::filesystem::file_size(path)) / 1e6 / frames.size();
  std::filesystem::remove(path);
}
BENCHMARK(BM_EncodeFfv1)->Arg(480)->Arg(960)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aviary

int main(int argc, char** argv) {
  // Single-threaded figures: one core (the background precomputation too).
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
