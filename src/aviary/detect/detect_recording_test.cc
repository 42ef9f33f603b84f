#include "aviary/detect/detect_recording.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aviary/detect/box_segmenter.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

cv::Point DiscCentre(int view, int frame) { return {20 + 2 * frame + 10 * view, 30 + view * 20}; }

// Two lossless views of a textured background with a static bright disc and a moving one.
void WriteRecording(const fs::path& dir, int frames) {
  fs::create_directories(dir);
  cv::theRNG().state = 99;
  for (int view = 0; view < 2; ++view) {
    cv::Mat background(90, 160, CV_8UC3);
    cv::randu(background, 40, 140);
    cv::GaussianBlur(background, background, cv::Size(5, 5), 1.5);
    cv::circle(background, {130, 70}, 8, cv::Scalar(230, 230, 230), cv::FILLED);
    cv::VideoWriter writer((dir / fmt::format("cam{}.mkv", view)).string(), cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 40.0, background.size());
    ASSERT_TRUE(writer.isOpened());
    for (int f = 0; f < frames; ++f) {
      cv::Mat image = background.clone();
      cv::circle(image, DiscCentre(view, f), 6, cv::Scalar(250, 250, 250), cv::FILLED);
      writer.write(image);
    }
  }
}

TEST(DetectRecording, PrerollThenTheAskedFramesInOrder) {
  testing::TempDir dir;
  WriteRecording(dir / "rec", 50);
  const Recording recording = Recording::Open(dir / "rec");
  DetectRecordingOptions options;
  options.start = 30;
  options.frames = 15;
  options.motion.preroll = 25;
  std::vector<long> progress;
  const auto result = DetectRecording(recording, dir / "a.rle", options,
                                      [&](long done, long total) {
                                        EXPECT_EQ(total, 15);
                                        progress.push_back(done);
                                      });
  EXPECT_EQ(result.frames, 15);
  EXPECT_EQ(result.preroll, 25);
  EXPECT_EQ(progress.size(), 15u);
  std::vector<DetectionCamera> cameras;
  const auto frames = ReadDetections(dir / "a.rle", &cameras);
  ASSERT_EQ(cameras.size(), 2u);
  EXPECT_EQ(cameras[1], (DetectionCamera{"cam1", 160, 90}));
  ASSERT_EQ(frames.size(), 15u);
  for (int i = 0; i < 15; ++i) {
    EXPECT_EQ(frames[i].frame, frame_t(30 + i));
    for (int view = 0; view < 2; ++view) {
      ASSERT_EQ(frames[i].views[view].size(), 1u) << "frame " << 30 + i << " view " << view;
      EXPECT_TRUE(frames[i].views[view][0].bbox().contains(DiscCentre(view, 30 + i)));
    }
  }
  // Views run in parallel; the file does not depend on it.
  DetectRecording(recording, dir / "b.rle", options);
  EXPECT_EQ(ReadTextFile(dir / "a.rle"), ReadTextFile(dir / "b.rle"));

  // From frame 0 there is nothing before: no pre-roll. (Learning frames that are then
  // detected was tried and taught the models the disc itself: nothing found in frames 0..20.)
  options.start = 0;
  options.frames = 25;
  EXPECT_EQ(DetectRecording(recording, dir / "c.rle", options).preroll, 0);
  const auto early = ReadDetections(dir / "c.rle");
  ASSERT_EQ(early.size(), 25u);
  // Frame 0 initializes the models (no masks), and while they learn fast at the start the
  // disc's trailing half, which has covered its pixels for several frames, counts as
  // background: only a crescent at its front is found. That is why the detector wants a
  // pre-roll (with one, above, whole discs are found).
  for (int view = 0; view < 2; ++view) {
    EXPECT_TRUE(early[0].views[view].empty());
    for (int f = 12; f < 25; ++f) {
      ASSERT_EQ(early[f].views[view].size(), 1u) << "frame " << f << " view " << view;
      const InstanceMask& mask = early[f].views[view][0];
      const cv::Point c = DiscCentre(view, f);
      EXPECT_FALSE((mask.bbox() & cv::Rect(c.x - 6, c.y - 6, 13, 13)).empty()) << "frame " << f;
      EXPECT_LT(mask.area(), 0.8 * CV_PI * 36) << "frame " << f;
    }
  }
  for (int view = 0; view < 2; ++view) {
    EXPECT_GT(frames[0].views[view][0].area(), 0.8 * CV_PI * 36) << "view " << view;
  }
}

// Two views, like WriteRecording's, with three discs: a static red one (a perched bird: the
// CNN's), a moving white one (background subtraction's) and a moving green one (both find it).
cv::Point MovingCentre(int view, int frame, int dy) { return {20 + 2 * frame + 6 * view, dy}; }

void WriteColourRecording(const fs::path& dir, int frames) {
  fs::create_directories(dir);
  cv::theRNG().state = 5;
  for (int view = 0; view < 2; ++view) {
    cv::Mat background(90, 160, CV_8UC3);
    cv::randu(background, 70, 150);
    cv::GaussianBlur(background, background, cv::Size(5, 5), 1.5);
    cv::circle(background, {135, 45}, 8, cv::Scalar(30, 30, 220), cv::FILLED);
    cv::VideoWriter writer((dir / fmt::format("cam{}.mkv", view)).string(), cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 40.0, background.size());
    ASSERT_TRUE(writer.isOpened());
    for (int f = 0; f < frames; ++f) {
      cv::Mat image = background.clone();
      cv::circle(image, MovingCentre(view, f, 20), 6, cv::Scalar(250, 250, 250), cv::FILLED);
      cv::circle(image, MovingCentre(view, f, 70), 6, cv::Scalar(40, 220, 40), cv::FILLED);
      writer.write(image);
    }
  }
}

TEST(DetectRecording, CnnAndMotionFused) {
  testing::TempDir dir;
  WriteColourRecording(dir / "rec", 45);
  const Recording recording = Recording::Open(dir / "rec");
  DetectRecordingOptions options;
  options.start = 30;
  options.frames = 10;
  options.motion.preroll = 30;
  options.fusion_prefer = FusionPrefer::kCnn;  // DESIGN's rule (the default keeps motion masks)
  options.cnn_every = 1;                       // the CNN on every frame, nothing reused
  options.segmenter = [] {
    return LoadSegmenter(fs::path(AVIARY_DETECT_TESTDATA) / "colour_blobs.onnx", {});
  };
  const auto result = DetectRecording(recording, dir / "fused.rle", options);
  EXPECT_EQ(result.frames, 10);
  EXPECT_EQ(result.masks, 10 * 2 * 3);
  EXPECT_EQ(result.cnn_masks, 10 * 2 * 2);
  EXPECT_EQ(result.duplicates, 10 * 2);  // the green disc, found by both
  const auto frames = ReadDetections(dir / "fused.rle");
  ASSERT_EQ(frames.size(), 10u);
  for (const auto& frame : frames) {
    const int f = static_cast<int>(frame.frame.value());
    for (int view = 0; view < 2; ++view) {
      const auto& masks = frame.views[view];
      ASSERT_EQ(masks.size(), 3u) << "frame " << f << " view " << view;
      // The CNN's first, in slot order (red, green), then the motion mask kept.
      EXPECT_EQ(masks[0].source, InstanceMask::kCnn);
      EXPECT_TRUE(masks[0].bbox().contains({135, 45}));
      EXPECT_EQ(masks[1].source, InstanceMask::kCnn);
      EXPECT_TRUE(masks[1].bbox().contains(MovingCentre(view, f, 70)));
      EXPECT_EQ(masks[2].source, InstanceMask::kMotion);
      EXPECT_TRUE(masks[2].bbox().contains(MovingCentre(view, f, 20)));
    }
  }
  // Deterministic whatever the scheduling of the views.
  DetectRecording(recording, dir / "again.rle", options);
  EXPECT_EQ(ReadTextFile(dir / "fused.rle"), ReadTextFile(dir / "again.rle"));

  // CNN alone: no pre-roll, only the two coloured discs.
  options.use_motion = false;
  const auto alone = DetectRecording(recording, dir / "cnn.rle", options);
  EXPECT_EQ(alone.preroll, 0);
  EXPECT_EQ(alone.masks, 10 * 2 * 2);
  EXPECT_EQ(alone.cnn_masks, alone.masks);
  // Neither detector: refused.
  options.segmenter = nullptr;
  EXPECT_THAT(testing::ErrorOf([&] { DetectRecording(recording, dir / "none.rle", options); }),
              ::testing::HasSubstr("--no-motion needs --model"));
  EXPECT_FALSE(fs::exists(dir / "none.rle"));
}

TEST(DetectRecording, FramesOutsideTheRecordingAreRefusedAndNothingIsWritten) {
  testing::TempDir dir;
  WriteRecording(dir / "rec", 10);
  const Recording recording = Recording::Open(dir / "rec");
  DetectRecordingOptions options;
  options.start = 5;
  options.frames = 6;
  try {
    DetectRecording(recording, dir / "x.rle", options);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("--frames 6: the recording has 5 frames from "
                                               "--start 5"));
  }
  options.start = 10;
  EXPECT_THROW(DetectRecording(recording, dir / "x.rle", options), InputError);
  EXPECT_FALSE(fs::exists(dir / "x.rle"));
}

}  // namespace
}  // namespace aviary

namespace aviary {
namespace {

TEST(FrameDetector, RunsTheCnnOnEveryNthFrameAndReusesItsMasksBetween) {
  int calls = 0;
  DetectRecordingOptions options;
  options.use_motion = false;
  options.cnn_every = 3;
  options.segmenter = [&] {
    return std::make_unique<BoxSegmenter>(std::vector{cv::Rect(10, 10, 4, 4)}, &calls);
  };
  FrameDetector detector(options, 2);
  const std::vector<cv::Mat> images(2, cv::Mat(40, 40, CV_8UC3, cv::Scalar::all(0)));
  for (int f = 0; f < 7; ++f) {
    const DetectionFrame out = detector.Detect(images, frame_t(100 + f));
    ASSERT_EQ(out.views.size(), 2u);
    ASSERT_EQ(out.views[1].size(), 1u);
    EXPECT_EQ(out.views[1][0].frame, frame_t(100 + f));  // reused masks carry their frame
    EXPECT_EQ(out.views[1][0].area(), 16);
  }
  EXPECT_EQ(calls, 2 * 3);  // frames 0, 3 and 6 of each of the 2 views
  EXPECT_EQ(detector.cnn_runs(), 6);
  options.cnn_every = 0;
  EXPECT_NE(testing::ErrorOf([&] { FrameDetector bad(options, 2); }).find("--cnn-every 0"),
            std::string::npos);
}

// --cnn-rerun-change: a view's CNN runs again, off schedule, when its reused mask's pixels have
// changed by more than the threshold (mean absolute grey levels) since its last run; a change
// outside the mask, in another view, or under the threshold does not.
TEST(FrameDetector, RerunsTheCnnOfAViewWhoseReusedMaskChanged) {
  int calls = 0;
  DetectRecordingOptions options;
  options.use_motion = false;
  options.cnn_every = 100;
  options.cnn_rerun_change = 10;
  options.segmenter = [&] {
    return std::make_unique<BoxSegmenter>(std::vector{cv::Rect(10, 10, 4, 4)}, &calls);
  };
  FrameDetector detector(options, 2);
  const cv::Mat still(40, 40, CV_8UC3, cv::Scalar::all(50));
  std::vector<cv::Mat> images(2, still);
  detector.Detect(images, frame_t(0));  // scheduled run of both views
  EXPECT_EQ(calls, 2);
  cv::Mat outside = still.clone();
  outside(cv::Rect(20, 20, 10, 10)).setTo(cv::Scalar::all(250));  // away from the 4x4 mask
  images = {outside, still};
  detector.Detect(images, frame_t(1));
  EXPECT_EQ(calls, 2);
  cv::Mat small = still.clone();
  small(cv::Rect(10, 10, 4, 4)).setTo(cv::Scalar::all(58));  // 8 grey levels inside: under 10
  images = {small, still};
  detector.Detect(images, frame_t(2));
  EXPECT_EQ(calls, 2);
  cv::Mat moved = still.clone();
  moved(cv::Rect(10, 10, 2, 4)).setTo(cv::Scalar::all(80));  // half the mask +30: mean 15
  images = {moved, still};
  detector.Detect(images, frame_t(3));
  EXPECT_EQ(calls, 3);  // view 0 only
  detector.Detect(images, frame_t(4));  // compared with frame 3 now: no change
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(detector.cnn_runs(), 3);
  options.cnn_rerun_change = -1;
  EXPECT_NE(testing::ErrorOf([&] { FrameDetector bad(options, 2); }).find("--cnn-rerun-change -1"),
            std::string::npos);
}

// --cnn-drop-change: a reused CNN mask whose pixels changed since the CNN's run is dropped
// (that mask only, that view only) and stays dropped until the CNN runs again; no extra run.
TEST(FrameDetector, DropsAReusedCnnMaskWhosePixelsChanged) {
  DetectRecordingOptions options;
  options.use_motion = false;
  options.cnn_every = 4;
  options.cnn_drop_change = 10;
  options.segmenter = [] {
    return std::make_unique<BoxSegmenter>(
        std::vector{cv::Rect(5, 5, 4, 4), cv::Rect(25, 25, 4, 4)});
  };
  FrameDetector detector(options, 2);
  const cv::Mat still(40, 40, CV_8UC3, cv::Scalar::all(50));
  std::vector<cv::Mat> images(2, still);
  EXPECT_EQ(detector.Detect(images, frame_t(0)).views[0].size(), 2u);  // the CNN's run
  cv::Mat left = still.clone();
  left(cv::Rect(5, 5, 4, 4)).setTo(cv::Scalar::all(58));  // 8 grey levels: under 10, kept
  images = {left, still};
  EXPECT_EQ(detector.Detect(images, frame_t(1)).views[0].size(), 2u);
  left(cv::Rect(5, 5, 4, 4)).setTo(cv::Scalar::all(130));  // the first bird left: +80
  images = {left, still};
  DetectionFrame out = detector.Detect(images, frame_t(2));
  ASSERT_EQ(out.views[0].size(), 1u);
  EXPECT_EQ(out.views[0][0].runs.front().row, 25);  // the second bird's mask stays
  EXPECT_EQ(out.views[1].size(), 2u);                // the other view is untouched
  EXPECT_EQ(detector.cnn_stale(), 1);
  images = {still, still};  // back as it was: the dropped mask does not come back
  EXPECT_EQ(detector.Detect(images, frame_t(3)).views[0].size(), 1u);
  EXPECT_EQ(detector.Detect(images, frame_t(4)).views[0].size(), 2u);  // the CNN's next run
  EXPECT_EQ(detector.cnn_runs(), 4);  // frames 0 and 4, two views: no extra runs
  EXPECT_EQ(detector.cnn_stale(), 1);
  options.cnn_drop_change = 256;
  EXPECT_NE(testing::ErrorOf([&] { FrameDetector bad(options, 2); }).find("--cnn-drop-change 256"),
            std::string::npos);

  // --cnn-change-frames 3: the change must last three consecutive frames; a frame back as it
  // was starts the count again.
  options.cnn_drop_change = 10;
  options.cnn_change_frames = 3;
  options.cnn_every = 10;
  FrameDetector later(options, 1);
  // Masks of a one-view detector at one frame.
  const auto masks_of = [](FrameDetector& d, const cv::Mat& image, int frame) {
    return d.Detect({image}, frame_t(frame)).views[0].size();
  };
  const auto masks_at = [&](const cv::Mat& image, int frame) {
    return masks_of(later, image, frame);
  };
  EXPECT_EQ(masks_at(still, 0), 2u);
  EXPECT_EQ(masks_at(left, 1), 2u);   // changed once
  EXPECT_EQ(masks_at(still, 2), 2u);  // back: the count starts again
  EXPECT_EQ(masks_at(left, 3), 2u);   // 1
  EXPECT_EQ(masks_at(left, 4), 2u);   // 2
  EXPECT_EQ(later.cnn_stale(), 0);
  EXPECT_EQ(masks_at(left, 5), 1u);   // 3: dropped
  EXPECT_EQ(later.cnn_stale(), 1);
  EXPECT_EQ(masks_at(still, 6), 1u);  // and it does not come back before the CNN's next run
  EXPECT_EQ(later.cnn_runs(), 1);
  EXPECT_EQ(later.cnn_reruns(), 0);

  // The same count before a re-run (--cnn-rerun-change): the CNN runs again on the third
  // changed frame, and its fresh masks (the two birds) come back.
  options.cnn_drop_change = 0;
  options.cnn_rerun_change = 10;
  FrameDetector rerun(options, 1);
  const auto rerun_masks_at = [&](const cv::Mat& image, int frame) {
    return masks_of(rerun, image, frame);
  };
  EXPECT_EQ(rerun_masks_at(still, 0), 2u);
  EXPECT_EQ(rerun_masks_at(left, 1), 2u);
  EXPECT_EQ(rerun_masks_at(left, 2), 2u);
  EXPECT_EQ(rerun.cnn_runs(), 1);
  EXPECT_EQ(rerun_masks_at(left, 3), 2u);  // third changed frame: run again
  EXPECT_EQ(rerun.cnn_runs(), 2);
  EXPECT_EQ(rerun.cnn_reruns(), 1);
  EXPECT_EQ(rerun_masks_at(left, 4), 2u);  // no change against the new run's frame
  EXPECT_EQ(rerun.cnn_runs(), 2);
  options.cnn_change_frames = 0;
  EXPECT_NE(testing::ErrorOf([&] { FrameDetector bad(options, 1); }).find("--cnn-change-frames 0"),
            std::string::npos);
}

// --cnn-drop-max-motion: a changed reused mask is stale only where background subtraction
// does not cover it. A bird the background models never learnt (they learnt the empty
// perch) that moves on leaves its mask on background: dropped. A bird they learnt (it sat
// there through the pre-roll) uncovers the perch as it leaves, which background subtraction
// takes for foreground: its mask is kept, as the first frames of a take-off need.
TEST(FrameDetector, DropsAChangedMaskOnlyWhereBackgroundSubtractionSeesNothing) {
  const cv::Mat empty(40, 60, CV_8UC3, cv::Scalar::all(130));
  cv::Mat birds = empty.clone();
  birds(cv::Rect(10, 10, 8, 8)).setTo(cv::Scalar::all(50));
  birds(cv::Rect(40, 10, 8, 8)).setTo(cv::Scalar::all(50));
  cv::Mat one_left = birds.clone();  // the first bird flew off: the perch shows again
  one_left(cv::Rect(10, 10, 8, 8)).setTo(cv::Scalar::all(130));
  const auto run = [&](double max_motion, const cv::Mat& learnt) {
    DetectRecordingOptions options;
    options.cnn_every = 10;
    options.cnn_drop_change = 10;
    options.cnn_drop_max_motion = max_motion;
    options.segmenter = [] {
      return std::make_unique<BoxSegmenter>(
          std::vector{cv::Rect(10, 10, 8, 8), cv::Rect(40, 10, 8, 8)});
    };
    FrameDetector detector(options, 1);
    for (int i = 0; i < 50; ++i) detector.Learn({learnt});
    detector.Detect({birds}, frame_t(0));  // the CNN's run
    DetectionFrame cnn;  // the CNN masks that went into the fusion
    detector.Detect({one_left}, frame_t(1), nullptr, &cnn);
    return std::pair{static_cast<int>(cnn.views[0].size()), detector.cnn_stale()};
  };
  // Background models of the empty perch: the first bird's mask is stale, dropped either way.
  EXPECT_EQ(run(0.5, empty), std::pair(1, 1L));
  EXPECT_EQ(run(1, empty), std::pair(1, 1L));
  // Background models of the perched birds: the uncovered perch is foreground, the mask stays
  // at 0.5; the change alone (1) drops it.
  EXPECT_EQ(run(0.5, birds), std::pair(2, 0L));
  EXPECT_EQ(run(1, birds), std::pair(1, 1L));
  DetectRecordingOptions bad;
  bad.cnn_drop_max_motion = -0.1;
  bad.segmenter = [] { return std::make_unique<BoxSegmenter>(std::vector<cv::Rect>{}); };
  EXPECT_NE(testing::ErrorOf([&] { FrameDetector d(bad, 1); }).find("--cnn-drop-max-motion -0.1"),
            std::string::npos);
}

}  // namespace
}  // namespace aviary
