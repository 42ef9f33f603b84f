// The learned segmenter's cost per view-frame (network + instances) at 480x300 and 960x600,
// plain and with --segnet-flip (flip:1, the network on the frame and its mirror image).
// The model is $AVIARY_SEGNET_MODEL when set (e.g. one made by `aviary detect train`), else
// one trained for a single step here (same architecture cost; its masks are meaningless).
// Frames are a blurred noise texture with dark ellipses. The network input size follows the
// model's reference width: a model trained at 480x300 sees 480x300 pixels either way, so set
// AVIARY_SEGNET_MODEL to state which case is measured.
#include <cstdlib>
#include <filesystem>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "aviary/detect/learned/training.h"

namespace aviary {
namespace {

cv::Mat Frame(int width, int height) {
  cv::RNG rng(5);
  cv::Mat bgr(height, width, CV_8UC3);
  cv::randu(bgr, 100, 200);
  cv::GaussianBlur(bgr, bgr, cv::Size(7, 7), 3);
  for (int k = 0; k < 15; ++k) {
    cv::ellipse(bgr, cv::Point(rng.uniform(0, width), rng.uniform(0, height)),
                cv::Size(width / 60, width / 120), 30, 0, 360, cv::Scalar(40, 60, 90), cv::FILLED);
  }
  return bgr;
}

std::filesystem::path Model() {
  if (const char* path = std::getenv("AVIARY_SEGNET_MODEL")) return path;
  const auto path = std::filesystem::temp_directory_path() / "aviary_bench_segnet.pt";
  TrainingImage image;
  image.bgr = Frame(96, 96);
  image.bird = cv::Mat::zeros(96, 96, CV_8UC1);
  image.core = image.bird.clone();
  TrainOptions options;
  options.epochs = 1;
  options.steps_per_epoch = 1;
  options.device = "cpu";
  TrainLearnedSegmenter({image}, {}, options, path);
  return path;
}

void BM_Segment(benchmark::State& state) {
  static const auto model = Model();
  LearnedSegmenterOptions options;
  options.flip = state.range(2) != 0;
  auto segmenter = LoadLearnedSegmenter(model, options);
  const cv::Mat frame = Frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(segmenter->Segment(frame, camera_t(0), frame_t(0)));
  }
  state.counters["ms_per_view_frame"] = benchmark::Counter(
      state.iterations() * 1e-3, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Segment)
    ->ArgNames({"width", "height", "flip"})
    ->ArgsProduct({{480}, {300}, {0, 1}})
    ->ArgsProduct({{960}, {600}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aviary

BENCHMARK_MAIN();
