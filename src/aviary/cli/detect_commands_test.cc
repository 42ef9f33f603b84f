// `aviary detect` and `aviary eval detections` run as a user would, on a tiny simulated scene.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aviary/detect/masks.h"
#include "aviary/util/atomic_file.h"
#include "aviary/cli/run_aviary.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

using testing::RunAviary;
using testing::RunResult;

TEST(DetectCli, SimulateDetectEvaluate) {
  testing::TempDir dir;
  const fs::path sim = dir / "sim", rle = dir / "detections.rle", json = dir / "eval.json";
  RunResult r = RunAviary(dir, fmt::format("simulate --seed 1 --duration 3 --width 160 "
                                           "--height 100 --codec ffv1 --out '{}'",
                                           sim.string()));
  ASSERT_EQ(r.status, 0) << r.err;

  // Birds are a few dozen pixels at 160x100: no opening, and smaller components kept than the
  // defaults (chosen for 960x600) would.
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --start 40 --preroll 40 "
                                 "--open-size 0 "
                                 "--min-area 4",
                                 (sim / "recording").string(), rle.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote"));
  EXPECT_THAT(r.out, HasSubstr("80 frames x 8 views"));
  EXPECT_THAT(r.err, HasSubstr("no --model given: CNN detection off, background subtraction only"));
  EXPECT_THAT(r.out, HasSubstr("after 40 frames of pre-roll"));
  EXPECT_THAT(r.err, HasSubstr("detect: 80 of 80 frames (100%)"));
  EXPECT_THAT(r.out, Not(HasSubstr("held:")));  // off by default
  const std::string effective = ReadTextFile(fs::path(rle.string() + ".options.toml"));
  EXPECT_THAT(effective, HasSubstr("command = 'detect'"));
  EXPECT_THAT(effective, HasSubstr("no_shadow_detection = false"));
  EXPECT_THAT(effective, HasSubstr("open_size = 0"));
  std::vector<DetectionCamera> cameras;
  const auto frames = ReadDetections(rle, &cameras);
  ASSERT_EQ(frames.size(), 80u);  // 3 s at 40 Hz, from frame 40
  EXPECT_EQ(frames[0].frame, frame_t(40));
  EXPECT_EQ(cameras.size(), 8u);
  EXPECT_EQ(cameras[0].width, 160);

  r = RunAviary(dir, fmt::format("eval detections --dataset '{}' --detections '{}' --json '{}' "
                                 "--min-pixels 10",
                                 sim.string(), rle.string(), json.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("precision  recall"));
  const auto result = nlohmann::json::parse(ReadTextFile(json));
  for (const char* part : {"overall", "perched", "flying"}) {
    for (const char* figure : {"precision", "recall"}) {
      const double value = result[part][figure].get<double>();
      EXPECT_GE(value, 0) << part << " " << figure;
      EXPECT_LE(value, 1) << part << " " << figure;
    }
  }
  ASSERT_EQ(result["per_view"].size(), 8u);
  EXPECT_EQ(result["per_view"][0]["camera"], cameras[0].name);
  EXPECT_GT(result["flying"]["truths"].get<long>(), 0);
  EXPECT_GT(result["perched"]["truths"].get<long>(), 0);
  // Background subtraction finds what moves and loses birds that sit still: the paper's point.
  // Measured for this scene (colour background models, the default): flying precision 0.943,
  // recall 0.933, perched recall 0.016 (grey: 0.948, 0.937, 0.013); the margins leave room for
  // codec and library versions.
  EXPECT_GT(result["flying"]["recall"].get<double>(),
            result["perched"]["recall"].get<double>() + 0.4);
  EXPECT_GT(result["flying"]["recall"].get<double>(), 0.6);
  EXPECT_GT(result["flying"]["precision"].get<double>(), 0.6);
  // Some sources only: this run has no CNN, so its masks alone are none.
  const fs::path cnn_json = dir / "cnn-only.json";
  r = RunAviary(dir, fmt::format("eval detections --dataset '{}' --detections '{}' --json '{}' "
                                 "--min-pixels 10 --sources cnn",
                                 sim.string(), rle.string(), cnn_json.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("masks of sources cnn only"));
  const auto cnn_only = nlohmann::json::parse(ReadTextFile(cnn_json));
  EXPECT_EQ(cnn_only["overall"]["masks"].get<long>(), 0);
  EXPECT_EQ(cnn_only["flying"]["found"].get<long>(), 0);
  EXPECT_EQ(cnn_only["flying"]["truths"], result["flying"]["truths"]);
  r = RunAviary(dir, fmt::format("eval detections --dataset '{}' --detections '{}' "
                                 "--sources motion,shade",
                                 sim.string(), rle.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("'shade' is not a mask source (motion, cnn, shadow, held)"));
  // Where the recall is lost, bird-view by bird-view.
  r = RunAviary(dir, fmt::format("eval detections --dataset '{}' --detections '{}' "
                                 "--min-pixels 10 --bird-views 3",
                                 sim.string(), rle.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("the 3 bird-views with the most misses"));
  r = RunAviary(dir, fmt::format("eval detections --dataset '{}' --detections '{}' "
                                 "--bird-views -1",
                                 sim.string(), rle.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--bird-views -1"));

  // Bad inputs: one clear message, exit 2, nothing written.
  const fs::path other = dir / "other.rle";
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}'", (dir / "nope").string(),
                                 other.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("nope"));
  EXPECT_FALSE(fs::exists(other));
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --model m.onnx",
                                 (sim / "recording").string(), other.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("m.onnx: model file not found"));
  EXPECT_FALSE(fs::exists(other));
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --model m.pt",
                                 (sim / "recording").string(), other.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("m.pt: cannot open the model file"));
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --no-motion",
                                 (sim / "recording").string(), other.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--no-motion needs --model"));
  const std::string onnx_model =
      (fs::path(AVIARY_SOURCE_DIR) / "src/aviary/detect/testdata/colour_blobs.onnx").string();
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --model '{}' "
                                 "--score-threshold 2",
                                 (sim / "recording").string(), other.string(), onnx_model));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--score-threshold must be in [0, 1] (got 2)"));
  EXPECT_FALSE(fs::exists(other));
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --model '{}' --segnet-flip",
                                 (sim / "recording").string(), other.string(), onnx_model));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--segnet-flip: "));
  EXPECT_THAT(r.err, HasSubstr("is not a learned segmenter (.pt)"));
  EXPECT_FALSE(fs::exists(other));
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --model '{}' "
                                 "--segnet-ensemble other.pt",
                                 (sim / "recording").string(), other.string(), onnx_model));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--segnet-ensemble: "));
  EXPECT_THAT(r.err, HasSubstr("is not a learned segmenter (.pt)"));
  EXPECT_FALSE(fs::exists(other));
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --hold-still-frames 10 "
                                 "--hold-change -1",
                                 (sim / "recording").string(), other.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--hold-change -1: grey levels in (0, 255]"));
  EXPECT_FALSE(fs::exists(other));
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --start 500",
                                 (sim / "recording").string(), other.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--start 500 is outside the recording's frames 0..119"));
  EXPECT_FALSE(fs::exists(other));

  fs::remove(json);
  WriteFileAtomically(dir / "wrong.rle", "frame,bird_id\n1,2\n");
  r = RunAviary(dir, fmt::format("eval detections --dataset '{}' --detections '{}' --json '{}'",
                                 sim.string(), (dir / "wrong.rle").string(), json.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("wrong.rle:1: not a detections file"));
  EXPECT_FALSE(fs::exists(json));

  fs::remove_all(sim / "truth" / "instances");
  r = RunAviary(dir, fmt::format("eval detections --dataset '{}' --detections '{}' --json '{}'",
                                 sim.string(), rle.string(), json.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("the dataset has no truth instance maps"));
  EXPECT_FALSE(fs::exists(json));
}

// The test ONNX model (src/aviary/detect/testdata) on a recording with a static red disc and
// a moving white one: the CNN finds the first, background subtraction the second.
TEST(DetectCli, ModelFusedAndAlone) {
  testing::TempDir dir;
  const fs::path rec = dir / "rec";
  fs::create_directories(rec);
  cv::theRNG().state = 3;
  cv::Mat background(90, 160, CV_8UC3);
  cv::randu(background, 70, 150);
  cv::GaussianBlur(background, background, cv::Size(5, 5), 1.5);
  cv::circle(background, {130, 60}, 8, cv::Scalar(30, 30, 220), cv::FILLED);
  cv::VideoWriter writer((rec / "cam0.mkv").string(), cv::CAP_FFMPEG,
                         cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 40.0, background.size());
  ASSERT_TRUE(writer.isOpened());
  for (int f = 0; f < 40; ++f) {
    cv::Mat image = background.clone();
    cv::circle(image, {20 + 2 * f, 25}, 6, cv::Scalar(250, 250, 250), cv::FILLED);
    writer.write(image);
  }
  writer.release();
  const std::string model =
      (fs::path(AVIARY_SOURCE_DIR) / "src/aviary/detect/testdata/colour_blobs.onnx").string();
  const fs::path cnn_out = dir / "cnn-out.rle";
  RunResult r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --model '{}' "
                                           "--start 20 --preroll 20 --score-threshold 0.9 "
                                           "--fusion-prefer cnn --cnn-out '{}' --cnn-every 1 "
                                           "--cnn-opening 0 --cnn-max-elongation 0",
                                           rec.string(), (dir / "fused.rle").string(), model,
                                           cnn_out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("CNN detection: onnx " + model + " (score >= 0.9, mask > 0.5), "
                               "fused with background subtraction (overlap >= 0.5, cnn masks kept)"));
  EXPECT_THAT(r.out, HasSubstr("20 frames x 1 views, 40 masks"));
  EXPECT_THAT(r.out, HasSubstr("CNN: ran on 20 view-frames, 20 masks; 0 motion masks dropped"));
  EXPECT_THAT(ReadTextFile(fs::path((dir / "fused.rle").string() + ".options.toml")),
              HasSubstr("score_threshold = 0.9"));
  for (const auto& frame : ReadDetections(dir / "fused.rle")) {
    ASSERT_EQ(frame.views[0].size(), 2u);
    EXPECT_EQ(frame.views[0][0].source, InstanceMask::kCnn);
    EXPECT_TRUE(frame.views[0][0].bbox().contains({130, 60}));
    EXPECT_EQ(frame.views[0][1].source, InstanceMask::kMotion);
  }
  // The CNN's masks as they went into the fusion, one per frame (the red disc), replayed
  // by --cnn-in with the same other options: the same detections, without the model.
  const auto recorded = ReadDetections(cnn_out);
  ASSERT_EQ(recorded.size(), 20u);
  for (const auto& frame : recorded) {
    ASSERT_EQ(frame.views[0].size(), 1u);
    EXPECT_EQ(frame.views[0][0].source, InstanceMask::kCnn);
    EXPECT_TRUE(frame.views[0][0].bbox().contains({130, 60}));
  }
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --cnn-in '{}' --start 20 "
                                 "--preroll 20 --fusion-prefer cnn --cnn-every 1 --cnn-opening 0 "
                                 "--cnn-max-elongation 0",
                                 rec.string(), (dir / "replayed.rle").string(), cnn_out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("CNN masks replayed from " + cnn_out.string() + " (score >= 0)"));
  EXPECT_THAT(r.out,
              HasSubstr("CNN: replayed on 20 view-frames, 20 masks; 0 motion masks dropped"));
  const auto fused = ReadDetections(dir / "fused.rle");
  const auto replayed = ReadDetections(dir / "replayed.rle");
  ASSERT_EQ(replayed.size(), fused.size());
  for (std::size_t i = 0; i < fused.size(); ++i) {
    EXPECT_EQ(replayed[i].frame, fused[i].frame);
    EXPECT_EQ(replayed[i].views, fused[i].views) << "frame " << fused[i].frame;
  }
  // A higher score threshold at replay drops the recorded masks (the disc scores < 1).
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --cnn-in '{}' --start 20 "
                                 "--preroll 20 --score-threshold 1 --cnn-every 1",
                                 rec.string(), (dir / "none.rle").string(), cnn_out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("CNN: replayed on 20 view-frames, 0 masks"));
  // Without --cnn-opening the recorded masks are not opened again (their run opened them):
  // the log says no opening and the effective options hold 0, not the default 0.5.
  EXPECT_THAT(r.err, Not(HasSubstr("opened by")));
  EXPECT_THAT(ReadTextFile(fs::path((dir / "none.rle").string() + ".options.toml")),
              HasSubstr("opening = 0.0\n"));
  // Replayed on every 5th frame and reused between, as a --cnn-every 5 run would; the disc
  // does not move, so the stale-mask drop keeps it and the detections are the same.
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --cnn-in '{}' --start 20 "
                                 "--preroll 20 --fusion-prefer cnn --cnn-every 5 --cnn-opening 0 "
                                 "--cnn-drop-change 10 --cnn-drop-max-motion 0.3",
                                 rec.string(), (dir / "every5.rle").string(), cnn_out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("CNN: replayed on 4 view-frames, 20 masks"));
  EXPECT_THAT(r.out, HasSubstr("CNN: 0 reused masks dropped as stale"));
  EXPECT_EQ(ReadDetections(dir / "every5.rle")[7].views, fused[7].views);
  // The opening applies to replayed masks too: the disc, opened by a smaller disc, stays one.
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --cnn-in '{}' --start 20 "
                                 "--preroll 20 --cnn-opening 0.5 --cnn-every 1",
                                 rec.string(), (dir / "opened.rle").string(), cnn_out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("opened by 0.5"));
  EXPECT_THAT(r.out, HasSubstr("CNN: replayed on 20 view-frames, 20 masks"));
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --cnn-in '{}' --start 20 "
                                 "--cnn-opening 2",
                                 rec.string(), (dir / "bad.rle").string(), cnn_out.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--cnn-opening must be in [0, 1]"));
  EXPECT_FALSE(fs::exists(dir / "bad.rle"));
  // Bad combinations and a file for other frames: a clear message, nothing written.
  const fs::path bad = dir / "bad.rle";
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {fmt::format("--cnn-in '{}' --model '{}'", cnn_out.string(), model),
            "--cnn-in and --model: give one CNN, not both"},
           {fmt::format("--cnn-in '{}' --start 20 --cnn-rerun-change 10", cnn_out.string()),
            "--cnn-rerun-change has no CNN to run again"},
           {fmt::format("--model '{}' --cnn-drop-change 10 --cnn-drop-max-motion 1.5", model),
            "--cnn-drop-max-motion 1.5: a share in [0, 1]"},
           {fmt::format("--cnn-in '{}' --start 10", cnn_out.string()),
            "no frame 10 (its next frame is 20"},
           {fmt::format("--cnn-out '{}'", (dir / "x.rle").string()), "--cnn-out needs --model"},
           {fmt::format("--model '{}' --cnn-out '{}'", model, bad.string()),
            "is the --out file"}}) {
    r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' {}", rec.string(),
                                   bad.string(), args));
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_THAT(r.err, HasSubstr(message)) << args;
    EXPECT_FALSE(fs::exists(bad)) << args;
  }

  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --model '{}' --no-motion",
                                 rec.string(), (dir / "cnn.rle").string(), model));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("alone (--no-motion)"));
  EXPECT_THAT(r.out, HasSubstr("40 frames x 1 views, 40 masks"));
  EXPECT_THAT(r.out, HasSubstr("after 0 frames of pre-roll"));
}

}  // namespace
}  // namespace aviary
