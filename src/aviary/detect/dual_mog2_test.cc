// DualThresholdMog2 against OpenCV's MOG2: on real video (OpenCV's sample vtest.avi, shared
// data) each of its two labels must be, pixel for pixel, what a cv::BackgroundSubtractorMOG2
// with that threshold gives, frame after frame (the models would drift apart at the first
// difference in the update rule, and the labels with them).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <opencv2/videoio.hpp>

#include "aviary/detect/dual_mog2.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

std::vector<cv::Mat> VtestFrames(int count, bool grey) {
  const auto path = testing::SharedDataDir() / "opencv-vtest" / "vtest.avi";
  cv::VideoCapture video(path.string(), cv::CAP_FFMPEG);
  EXPECT_TRUE(video.isOpened()) << path << " cannot be opened";
  std::vector<cv::Mat> frames;
  cv::Mat frame;
  while (static_cast<int>(frames.size()) < count && video.read(frame)) {
    if (grey) cv::cvtColor(frame, frame, cv::COLOR_BGR2GRAY);
    frames.push_back(frame.clone());
  }
  EXPECT_EQ(static_cast<int>(frames.size()), count);
  return frames;
}

struct Agreement {
  long differing = 0, foreground = 0, shadow = 0;
};

// Labels counted from the second frame (on the first, MOG2 takes every pixel for a shadow).
void Count(const cv::Mat& ours, const cv::Mat& theirs, bool count_labels, Agreement* a) {
  ASSERT_EQ(ours.size(), theirs.size());
  ASSERT_EQ(ours.type(), CV_8UC1);
  a->differing += cv::countNonZero(ours != theirs);
  if (!count_labels) return;
  a->foreground += cv::countNonZero(theirs == 255);
  a->shadow += cv::countNonZero(theirs == 127);
}

// Runs both on the frames; `rate` as MOG2's learningRate argument; `vectorised`: the AVX2
// update of eight pixels at a time (the default where the CPU has it) or the scalar one.
void ExpectSameLabels(const std::vector<cv::Mat>& frames, double rate, bool shadows,
                      int history, bool vectorised) {
  constexpr double kStrict = 64, kWeak = 9;
  DualThresholdMog2 dual(history, kStrict, kWeak, shadows);
  dual.set_vectorised(vectorised);
  ASSERT_EQ(dual.vectorised(), vectorised);
  auto strict = cv::createBackgroundSubtractorMOG2(history, kStrict, shadows);
  auto weak = cv::createBackgroundSubtractorMOG2(history, kWeak, shadows);
  Agreement s, w;
  cv::Mat ours_strict, ours_weak, cv_strict, cv_weak;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    dual.Apply(frames[f], rate, &ours_strict, &ours_weak);
    strict->apply(frames[f], cv_strict, rate);
    weak->apply(frames[f], cv_weak, rate);
    const long before = s.differing + w.differing;
    Count(ours_strict, cv_strict, f > 0, &s);
    Count(ours_weak, cv_weak, f > 0, &w);
    ASSERT_EQ(s.differing + w.differing, before) << "first difference in frame " << f;
  }
  // The comparison means something only where both labels occur, and differ from each other.
  EXPECT_GT(s.foreground, 1000);
  EXPECT_GT(w.foreground, s.foreground);
  if (shadows) {
    EXPECT_GT(s.shadow, 1000);
  } else {
    EXPECT_EQ(s.shadow + w.shadow, 0);
  }
  std::printf("%zu frames: strict %ld foreground / %ld shadow pixels, weak %ld / %ld, "
              "differing from OpenCV: %ld, %ld\n",
              frames.size(), s.foreground, s.shadow, w.foreground, w.shadow, s.differing,
              w.differing);
}

// Both update paths; the vectorised one only where the CPU has AVX2 (said, not hidden).
std::vector<bool> Paths() {
  if (DualThresholdMog2::VectorisedAvailable()) return {false, true};
  std::printf("this CPU has no AVX2: the scalar update alone is tested\n");
  return {false};
}

TEST(DualThresholdMog2, ColourLabelsAreOpenCvsMog2AtEachThreshold) {
  const auto frames = VtestFrames(60, false);
  for (const bool vectorised : Paths()) {
    SCOPED_TRACE(vectorised ? "vectorised" : "scalar");
    ExpectSameLabels(frames, -1, true, 500, vectorised);
  }
}

TEST(DualThresholdMog2, GreyFixedRateNoShadowsAndShortHistoryToo) {
  const auto grey = VtestFrames(40, true);
  for (const bool vectorised : Paths()) {
    SCOPED_TRACE(vectorised ? "vectorised" : "scalar");
    ExpectSameLabels(grey, -1, true, 500, vectorised);
    ExpectSameLabels(grey, 0.01, false, 500, vectorised);
    // history 10: the automatic rate settles within the frames and modes get pruned.
    ExpectSameLabels(grey, -1, true, 10, vectorised);
  }
}

// A width that is no multiple of eight: the last pixels of each row take the scalar update
// beside the vectorised one, a column band not aligned to the frame's rows' starts.
TEST(DualThresholdMog2, RowsOfNoMultipleOfEightPixelsToo) {
  auto frames = VtestFrames(30, false);
  for (auto& frame : frames) frame = frame(cv::Rect(3, 0, frame.cols - 6, frame.rows)).clone();
  ASSERT_NE(frames[0].cols % 8, 0);
  for (const bool vectorised : Paths()) {
    SCOPED_TRACE(vectorised ? "vectorised" : "scalar");
    ExpectSameLabels(frames, -1, true, 500, vectorised);
  }
}

TEST(DualThresholdMog2, ANewSizeStartsANewModel) {
  const auto frames = VtestFrames(3, false);
  DualThresholdMog2 dual(500, 64, 9, true);
  cv::Mat strict, weak;
  dual.Apply(frames[0], -1, &strict, &weak);
  dual.Apply(frames[1], -1, &strict, &weak);
  cv::Mat half;
  cv::resize(frames[2], half, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  dual.Apply(half, -1, &strict, &weak);
  ASSERT_EQ(strict.size(), half.size());
  // The labels of a fresh model's first frame (every pixel its own new mode, which the shadow
  // test takes for a shadow of itself), not those of the old model's third frame.
  auto fresh = cv::createBackgroundSubtractorMOG2(500, 64, true);
  cv::Mat first;
  fresh->apply(half, first, -1);
  EXPECT_EQ(cv::countNonZero(strict != first), 0);
  EXPECT_GT(cv::countNonZero(first == 127), static_cast<int>(half.total() * 9 / 10));
  EXPECT_EQ(cv::countNonZero(weak != first), 0);
}

// StrongestMeans gives what the model learnt; Restart makes the model take the frame at the
// given pixels for its background at once, and leaves every other pixel as it was.
TEST(DualThresholdMog2, StrongestMeansAndRestart) {
  const cv::Mat grey(20, 30, CV_8UC3, cv::Scalar(100, 110, 120));
  cv::Mat dark = grey.clone();
  dark.setTo(cv::Scalar(20, 30, 40));
  for (const bool vectorised : Paths()) {
    SCOPED_TRACE(vectorised ? "vectorised" : "scalar");
    DualThresholdMog2 dual(500, 64, 9, true);
    dual.set_vectorised(vectorised);
    cv::Mat strict, weak, means;
    for (int f = 0; f < 50; ++f) dual.Apply(grey, -1, &strict, &weak);
    const cv::Rect box(3, 4, 10, 6);
    dual.StrongestMeans(box, &means);
    ASSERT_EQ(means.size(), box.size());
    ASSERT_EQ(means.type(), CV_8UC3);
    EXPECT_EQ(cv::countNonZero(means.reshape(1) != grey(box).reshape(1)), 0);
    // The dark frame: foreground everywhere; restarted on rows 5..7, columns 2..11, it is
    // background there on the next dark frame and still foreground elsewhere.
    dual.Apply(dark, -1, &strict, &weak);
    EXPECT_EQ(cv::countNonZero(strict == 255), static_cast<int>(grey.total()));
    std::vector<MaskRun> runs;
    for (int row = 5; row < 8; ++row) runs.push_back({row, 2, 12});
    dual.Restart(runs, dark);
    dual.StrongestMeans(cv::Rect(2, 5, 10, 3), &means);
    EXPECT_EQ(cv::countNonZero(means.reshape(1) != dark(cv::Rect(2, 5, 10, 3)).reshape(1)), 0);
    dual.Apply(dark, -1, &strict, &weak);
    EXPECT_EQ(cv::countNonZero(strict(cv::Rect(2, 5, 10, 3))), 0);
    EXPECT_EQ(cv::countNonZero(weak(cv::Rect(2, 5, 10, 3))), 0);
    EXPECT_EQ(cv::countNonZero(strict == 255), static_cast<int>(grey.total()) - 30);
  }
}

}  // namespace
}  // namespace aviary
