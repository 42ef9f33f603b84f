// Detection cost on one core, per view-frame, for a simulated 15-bird scene filmed by the
// 8-camera rig at 960x600 (H.264, 3 s simulated once into a temporary directory first):
// All counters are wall-clock milliseconds per view-frame (steady_clock). OpenCV and TBB are
// held to one thread; FFmpeg's H.264 decoder may still use threads of its own.
//   BM_Decode        decoding alone (MultiViewReader, every view of a frame);
//   BM_Motion        decoding + MOG2 + clean-up + components, with the two timed apart in the
//                    same loop: counters decode_ms, motion_ms and motion_over_decode; on the
//                    grey or the colour frame, without or with hysteresis (weak:9), the
//                    enclosed-shadow join (join_tenths:5), at half resolution (downscale:2),
//                    with the ghost test (ghost:4, --ghost-still-frames 4);
//   BM_BackgroundModel the background model alone on decoded frames: two OpenCV MOG2 models
//                    (kind 0), one (kind 1), or DualThresholdMog2's one model with both labels
//                    (kind 2);
//   BM_VectorisedModel DualThresholdMog2's AVX2 update against its scalar one (the same bits),
//                    two models on the same frames, the two timed in turn every view-frame so
//                    that the machine's noise falls on both alike: model alone (detector:0) or
//                    the whole MotionDetector with its clean-up (detector:1), at downscale 1 or 2;
//   BM_CleanUp       the clean-up of one view-frame's MOG2 labels (its four binary images: the
//                    foreground and the non-background at both hysteresis thresholds, each
//                    thresholded, opened by a 3x3 and closed by a 5x5 ellipse) with OpenCV's
//                    cv::threshold + cv::morphologyEx against the packed images of
//                    binary_morphology.h, timed in turn on the same labels; the benchmark stops
//                    with an error if the two differ by a pixel;
//   BM_Hysteresis    the hysteresis of one view-frame (the components of the weak labels'
//                    clean-up that touch the strict one's, for the foreground and for the
//                    non-background): one OpenCV flood fill per kept component, as the detector
//                    did until 2026-12-21, against Hysteresis (binary_morphology.h) on the
//                    packed images, timed in turn; an error if the two differ by a pixel;
//   BM_OnnxTestModel the test ONNX model (src/aviary/detect/testdata/colour_blobs.onnx) on
//                    decoded frames: inference + decoding of its outputs.
#include <array>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <tbb/global_control.h>
#include <unistd.h>

#include "aviary/detect/binary_morphology.h"
#include "aviary/detect/dual_mog2.h"
#include "aviary/detect/motion_detector.h"
#include "aviary/detect/segmenter.h"
#include "aviary/io/frame_reader.h"
#include "aviary/io/recording.h"
#include "aviary/sim/simulate.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Scene {
  fs::path dir;
  std::unique_ptr<Recording> recording;
  ~Scene() {
    std::error_code error;
    fs::remove_all(dir, error);
  }
};

const Scene& TheScene() {
  static Scene s;
  if (!s.recording) {
    s.dir = fs::temp_directory_path() / ("aviary_detect_bench_" + std::to_string(getpid()));
    fs::remove_all(s.dir);
    fs::create_directories(s.dir);
    SimulateOptions options;
    options.seed = 1;
    options.duration_s = 3;
    options.width = 960;
    options.height = 600;
    options.birds = 15;
    options.out = s.dir / "sim";
    RunSimulation(options, "# detect_bench\n");
    s.recording = std::make_unique<Recording>(Recording::Open(options.out / "recording"));
  }
  return s;
}

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

// The counters of a benchmark that times a baseline and a new way in turn on the same
// view-frames: <baseline>_ms and <ours>_ms a view-frame, and <baseline>_over_<ours>.
void TurnCounters(benchmark::State& state, const std::string& baseline, Clock::duration base,
                  const std::string& ours, Clock::duration own, long view_frames) {
  state.counters[baseline + "_ms"] = Ms(base) / view_frames;
  state.counters[ours + "_ms"] = Ms(own) / view_frames;
  state.counters[baseline + "_over_" + ours] = Ms(base) / Ms(own);
}

// Reads the next frame of every view, from the start again at the end.
void ReadLooping(MultiViewReader& reader, std::vector<cv::Mat>& images) {
  if (!reader.Read(images)) {
    reader.Seek(frame_t(0));
    reader.Read(images);
  }
}

void BM_Decode(benchmark::State& state) {
  MultiViewReader reader(*TheScene().recording);
  std::vector<cv::Mat> images;
  long view_frames = 0;
  const auto start = Clock::now();
  for (auto _ : state) {
    ReadLooping(reader, images);
    view_frames += static_cast<long>(images.size());
  }
  state.counters["decode_ms"] = Ms(Clock::now() - start) / view_frames;
}
BENCHMARK(BM_Decode)->Unit(benchmark::kMillisecond);

void BM_Motion(benchmark::State& state) {
  MultiViewReader reader(*TheScene().recording);
  const int views = static_cast<int>(reader.camera_count());
  MotionDetectorOptions options;
  options.colour = state.range(0) != 0;  // the model on the BGR frame (1) or on its grey (0)
  options.weak_var_threshold = static_cast<double>(state.range(1));  // hysteresis (0: off)
  options.shadow_join_share = static_cast<double>(state.range(2)) / 10;  // tenths (0: off)
  options.downscale = static_cast<int>(state.range(3));  // --motion-downscale
  options.ghost_still_frames = static_cast<int>(state.range(4));  // --ghost-still-frames
  MotionDetector detector(options, views);
  std::vector<cv::Mat> images;
  for (int f = 0; f < 20; ++f) {  // a short warm-up: the model's start-up is not timed
    ReadLooping(reader, images);
    for (int v = 0; v < views; ++v) detector.Learn(v, images[v]);
  }
  Clock::duration decode{}, motion{};
  long view_frames = 0, masks = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    ReadLooping(reader, images);
    const auto t1 = Clock::now();
    for (int v = 0; v < views; ++v) {
      masks += static_cast<long>(detector.Detect(v, images[v], frame_t(0)).size());
    }
    const auto t2 = Clock::now();
    decode += t1 - t0;
    motion += t2 - t1;
    view_frames += views;
  }
  state.counters["decode_ms"] = Ms(decode) / view_frames;
  state.counters["motion_ms"] = Ms(motion) / view_frames;
  state.counters["motion_over_decode"] = Ms(motion) / Ms(decode);
  state.counters["masks_per_view_frame"] = double(masks) / view_frames;
}
BENCHMARK(BM_Motion)
    ->ArgNames({"colour", "weak", "join_tenths", "downscale", "ghost"})
    ->Args({0, 0, 0, 1, 0})
    ->Args({1, 0, 0, 1, 0})
    ->Args({1, 9, 0, 1, 0})
    ->Args({1, 9, 0, 1, 4})
    ->Args({1, 9, 5, 1, 0})
    ->Args({1, 9, 0, 2, 0})
    ->Unit(benchmark::kMillisecond);

// The background model alone on 16 decoded frames of every view (decoding not timed): two
// OpenCV MOG2 models at the strict and the weak threshold (kind 0, the hysteresis before
// 2026-12-21), one (kind 1, no hysteresis) or DualThresholdMog2 with both labels (kind 2; its
// update's two paths against each other: BM_VectorisedModel).
void BM_BackgroundModel(benchmark::State& state) {
  MultiViewReader reader(*TheScene().recording);
  const int views = static_cast<int>(reader.camera_count());
  std::vector<std::vector<cv::Mat>> frames;
  std::vector<cv::Mat> images;
  for (int f = 0; f < 16; ++f) {
    ReadLooping(reader, images);
    frames.emplace_back();
    for (const auto& image : images) frames.back().push_back(image.clone());
  }
  const int kind = static_cast<int>(state.range(0));
  std::vector<cv::Ptr<cv::BackgroundSubtractorMOG2>> strict, weak;
  std::vector<std::unique_ptr<DualThresholdMog2>> dual;
  for (int v = 0; v < views; ++v) {
    if (kind == 2) {
      dual.push_back(std::make_unique<DualThresholdMog2>(500, 64, 9, true));
    } else {
      strict.push_back(cv::createBackgroundSubtractorMOG2(500, 64, true));
      if (kind == 0) weak.push_back(cv::createBackgroundSubtractorMOG2(500, 9, true));
    }
  }
  cv::Mat a, b;
  const auto apply = [&](int v, const cv::Mat& image) {
    if (kind == 2) {
      dual[v]->Apply(image, -1, &a, &b);
    } else {
      strict[v]->apply(image, a, -1);
      if (kind == 0) weak[v]->apply(image, b, -1);
    }
  };
  for (const auto& set : frames) {  // the models' allocation and first frames are not timed
    for (int v = 0; v < views; ++v) apply(v, set[v]);
  }
  long f = 0, view_frames = 0;
  const auto start = Clock::now();
  for (auto _ : state) {
    const auto& set = frames[static_cast<std::size_t>(f++ % 16)];
    for (int v = 0; v < views; ++v) apply(v, set[v]);
    view_frames += views;
  }
  state.counters["model_ms"] = Ms(Clock::now() - start) / view_frames;
}
BENCHMARK(BM_BackgroundModel)
    ->ArgName("kind")
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);

void BM_VectorisedModel(benchmark::State& state) {
  MultiViewReader reader(*TheScene().recording);
  const int views = static_cast<int>(reader.camera_count());
  const bool detector = state.range(0) != 0;
  MotionDetectorOptions options;
  options.downscale = static_cast<int>(state.range(1));
  std::vector<std::unique_ptr<MotionDetector>> detectors;  // [0] vectorised, [1] scalar
  std::vector<std::vector<std::unique_ptr<DualThresholdMog2>>> models(2);
  for (int path = 0; path < 2; ++path) {
    options.vectorised_model = path == 0;
    detectors.push_back(std::make_unique<MotionDetector>(options, views));
    for (int v = 0; v < views; ++v) {
      models[path].push_back(std::make_unique<DualThresholdMog2>(500, 64, 9, true));
      models[path].back()->set_vectorised(path == 0);
    }
  }
  if (!models[0][0]->vectorised()) {
    state.SkipWithError("this CPU has no AVX2: no vectorised update to compare");
    return;
  }
  cv::Mat a, b;
  std::vector<cv::Mat> images;
  for (int f = 0; f < 20; ++f) {  // warm-up, not timed
    ReadLooping(reader, images);
    for (int path = 0; path < 2; ++path) {
      for (int v = 0; v < views; ++v) {
        if (detector) {
          detectors[path]->Learn(v, images[v]);
        } else {
          models[path][v]->Apply(images[v], -1, &a, &b);
        }
      }
    }
  }
  Clock::duration spent[2]{};
  long view_frames = 0, iteration = 0;
  for (auto _ : state) {
    ReadLooping(reader, images);
    for (int v = 0; v < views; ++v) {
      for (int turn = 0; turn < 2; ++turn) {
        const int path = (turn + iteration) % 2;  // which goes first alternates
        const auto t0 = Clock::now();
        if (detector) {
          benchmark::DoNotOptimize(detectors[path]->Detect(v, images[v], frame_t(0)));
        } else {
          models[path][v]->Apply(images[v], -1, &a, &b);
        }
        spent[path] += Clock::now() - t0;
      }
    }
    ++iteration;
    view_frames += views;
  }
  TurnCounters(state, "scalar", spent[1], "vectorised", spent[0], view_frames);
}
BENCHMARK(BM_VectorisedModel)
    ->ArgNames({"detector", "downscale"})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond);

// The detector's background model for every view (DualThresholdMog2 at the default
// thresholds), settled on the recording's next 20 frame-sets (not timed).
std::vector<std::unique_ptr<DualThresholdMog2>> SettledModels(MultiViewReader& reader,
                                                              int views) {
  std::vector<std::unique_ptr<DualThresholdMog2>> models;
  for (int v = 0; v < views; ++v) {
    models.push_back(std::make_unique<DualThresholdMog2>(500, 64, 9, true));
  }
  std::vector<cv::Mat> images;
  cv::Mat strict, weak;
  for (int f = 0; f < 20; ++f) {
    ReadLooping(reader, images);
    for (int v = 0; v < views; ++v) models[v]->Apply(images[v], -1, &strict, &weak);
  }
  return models;
}

void BM_CleanUp(benchmark::State& state) {
  MultiViewReader reader(*TheScene().recording);
  const int views = static_cast<int>(reader.camera_count());
  auto models = SettledModels(reader, views);
  std::vector<cv::Mat> images;
  std::vector<std::array<cv::Mat, 2>> labels(views);  // per view: strict and weak labels
  const cv::Mat open = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  const cv::Mat close = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));
  BinaryMorphology packed_open(open), packed_close(close);
  BitImage bits;
  cv::Mat by_opencv[4], by_packing[4];
  Clock::duration spent[2]{};
  long view_frames = 0, iteration = 0;
  for (auto _ : state) {
    ReadLooping(reader, images);
    for (int v = 0; v < views; ++v) {
      models[v]->Apply(images[v], -1, &labels[v][0], &labels[v][1]);
      for (int turn = 0; turn < 2; ++turn) {
        const int path = (turn + iteration) % 2;  // which goes first alternates
        const auto t0 = Clock::now();
        for (int k = 0; k < 4; ++k) {
          const cv::Mat& raw = labels[v][k / 2];
          const int threshold = k % 2 == 0 ? 200 : 0;  // foreground; not background
          if (path == 0) {
            cv::threshold(raw, by_opencv[k], threshold, 255, cv::THRESH_BINARY);
            cv::morphologyEx(by_opencv[k], by_opencv[k], cv::MORPH_OPEN, open);
            cv::morphologyEx(by_opencv[k], by_opencv[k], cv::MORPH_CLOSE, close);
          } else {
            bits.Pack(raw, static_cast<std::uint8_t>(threshold));
            packed_open.Open(&bits);
            packed_close.Close(&bits);
            bits.Unpack(&by_packing[k]);
          }
        }
        spent[path] += Clock::now() - t0;
      }
      for (int k = 0; k < 4; ++k) {
        if (cv::norm(by_opencv[k], by_packing[k], cv::NORM_INF) != 0) {
          state.SkipWithError("the packed clean-up differs from OpenCV's");
          return;
        }
      }
    }
    ++iteration;
    view_frames += views;
  }
  TurnCounters(state, "opencv", spent[0], "packed", spent[1], view_frames);
}
BENCHMARK(BM_CleanUp)->Unit(benchmark::kMillisecond);

// The hysteresis as the detector did it until 2026-12-21, the baseline of BM_Hysteresis: one
// OpenCV flood fill (8-connected, on weak | strong) from each strong pixel not yet filled.
void FloodFillHysteresis(const cv::Mat& strong, cv::Mat* weak, cv::Mat* fill, cv::Mat* kept) {
  cv::bitwise_or(*weak, strong, *weak);
  fill->create(strong.rows + 2, strong.cols + 2, CV_8UC1);
  fill->setTo(0);
  constexpr int kFlags = 8 | cv::FLOODFILL_MASK_ONLY | (255 << 8);
  for (int r = 0; r < strong.rows; ++r) {
    const std::uint8_t* on = strong.ptr<std::uint8_t>(r);
    const std::uint8_t* done = fill->ptr<std::uint8_t>(r + 1) + 1;
    for (int c = 0; c < strong.cols; ++c) {
      if (on[c] == 0 || done[c] != 0) continue;
      cv::floodFill(*weak, *fill, cv::Point(c, r), 255, nullptr, 0, 0, kFlags);
    }
  }
  (*fill)(cv::Rect(1, 1, strong.cols, strong.rows)).copyTo(*kept);
}

void BM_Hysteresis(benchmark::State& state) {
  MultiViewReader reader(*TheScene().recording);
  const int views = static_cast<int>(reader.camera_count());
  auto models = SettledModels(reader, views);
  std::vector<cv::Mat> images;
  cv::Mat strict, weak;
  BinaryMorphology open(cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  BinaryMorphology close(cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  Hysteresis hysteresis;
  BitImage packed[4], kept;
  cv::Mat cleaned[4], weak_copy, fill, by_fills, by_runs;
  Clock::duration spent[2]{};
  long view_frames = 0, iteration = 0;
  for (auto _ : state) {
    ReadLooping(reader, images);
    for (int v = 0; v < views; ++v) {
      models[v]->Apply(images[v], -1, &strict, &weak);
      for (int k = 0; k < 4; ++k) {  // the clean-ups, not timed: [0] strict and [1] weak
        // foreground, [2] and [3] the same of the non-background
        packed[k].Pack(k % 2 == 0 ? strict : weak, k < 2 ? 200 : 0);
        open.Open(&packed[k]);
        close.Close(&packed[k]);
        packed[k].Unpack(&cleaned[k]);
      }
      for (int pair = 0; pair < 2; ++pair) {  // the foreground, then the non-background
        for (int turn = 0; turn < 2; ++turn) {
          const int path = (turn + iteration) % 2;  // which goes first alternates
          if (path == 0) cleaned[2 * pair + 1].copyTo(weak_copy);  // the fills write into it
          const auto t0 = Clock::now();
          if (path == 0) {
            FloodFillHysteresis(cleaned[2 * pair], &weak_copy, &fill, &by_fills);
          } else {
            hysteresis.KeepTouching(packed[2 * pair], packed[2 * pair + 1], &kept);
            kept.Unpack(&by_runs);
          }
          spent[path] += Clock::now() - t0;
        }
        if (cv::norm(by_fills, by_runs, cv::NORM_INF) != 0) {
          state.SkipWithError("the packed hysteresis differs from the flood fills'");
          return;
        }
      }
    }
    ++iteration;
    view_frames += views;
  }
  TurnCounters(state, "flood_fills", spent[0], "packed", spent[1], view_frames);
}
BENCHMARK(BM_Hysteresis)->Unit(benchmark::kMillisecond);

void BM_OnnxTestModel(benchmark::State& state) {
  MultiViewReader reader(*TheScene().recording);
  std::vector<cv::Mat> images, frames;
  ReadLooping(reader, images);
  for (const auto& image : images) frames.push_back(image.clone());
  SegmenterOptions options;
  options.threads = 1;
  auto segmenter =
      LoadSegmenter(fs::path(AVIARY_DETECT_TESTDATA) / "colour_blobs.onnx", options);
  long i = 0;
  const auto start = Clock::now();
  for (auto _ : state) {
    const auto& frame = frames[static_cast<std::size_t>(i % static_cast<long>(frames.size()))];
    benchmark::DoNotOptimize(segmenter->Segment(frame, camera_t(0), frame_t(0)));
    ++i;
  }
  state.counters["onnx_ms"] = Ms(Clock::now() - start) / i;
}
BENCHMARK(BM_OnnxTestModel)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aviary

int main(int argc, char** argv) {
  // Single-threaded figures: one core (OpenCV's own loops too).
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
