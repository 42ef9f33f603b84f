// Background subtraction on a real video: OpenCV's sample vtest.avi (shared data,
// opencv-vtest/: 768x576, 795 frames, pedestrians on a square filmed by a static camera).
// The figures measured with this test and why its bounds are what they are: docs/detect.md
// ("Real video").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aviary/detect/motion_detector.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

// Regions no one walks through in frames 0..299 (seen in the video): the lawn in the
// foreground, below the path, and the brick facade of the building at the back.
const cv::Rect kLawn(0, 400, 380, 176);
const cv::Rect kFacade(320, 0, 260, 100);

TEST(MotionVideo, PedestriansFoundStaticBackgroundQuiet) {
  // The defaults, then with hysteresis (--weak-var-threshold 9): the same bounds hold, the
  // weak model's noise stays out on real video too.
  // Shadow masks on or off: without the join of enclosed shadow patches the foreground masks
  // must be the same (shadows come apart as masks of their own, which are not people), and
  // the shadows stay off the static background. With the join (--shadow-join-share 0.5, off
  // by default) the foreground takes in the patches of people MOG2 labels shadow (dark hair,
  // hands, bags) and the same bounds hold.
  std::map<double, std::pair<long, long>> motion_checksum;  // weak -> (masks, pixels)
  ASSERT_EQ(MotionDetectorOptions{}.shadow_join_share, 0.0);  // the defaults: no join
  const double join = 0.5;
  // All but the last without the ghost test (on by default, --ghost-still-frames 4), whose
  // checksums they give; the last with it: people who stand still are not taken for ghosts
  // (their edges are the frame's), and the same bounds hold.
  using Setting = std::tuple<double, bool, double, int>;
  for (const auto& [weak, shadow_masks, join_share, ghost] : std::vector<Setting>{
           {0.0, false, 0.0, 0}, {0.0, true, 0.0, 0}, {0.0, true, join, 0},
           {9.0, false, 0.0, 0}, {9.0, true, 0.0, 0}, {9.0, true, join, 0}, {9.0, true, 0.0, 4}}) {
    SCOPED_TRACE(weak);
    SCOPED_TRACE(shadow_masks);
    SCOPED_TRACE(join_share);
    SCOPED_TRACE(ghost);
    const auto path = testing::SharedDataDir() / "opencv-vtest" / "vtest.avi";
    cv::VideoCapture video(path.string(), cv::CAP_FFMPEG);
    ASSERT_TRUE(video.isOpened()) << path << " cannot be opened";
    MotionDetectorOptions options;  // the defaults, except that whole blobs are measured
    options.weak_var_threshold = weak;
    options.shadow_masks = shadow_masks;
    options.shadow_join_share = join_share;
    options.ghost_still_frames = ghost;
    options.max_pixels = std::numeric_limits<int>::max();
    MotionDetector detector(options, 1);
    cv::Mat frame;
    constexpr int kWarmup = 100, kDetected = 200;
    constexpr int kPedestrianMin = 300, kPedestrianMax = 6000;  // pixels
    for (int f = 0; f < kWarmup; ++f) {
      ASSERT_TRUE(video.read(frame)) << "frame " << f;
      ASSERT_EQ(frame.size(), cv::Size(768, 576));
      detector.Learn(0, frame);
    }
    int fewest = std::numeric_limits<int>::max(), most = 0, largest = 0;
    long pedestrian_blobs = 0, upright = 0, lawn = 0, facade = 0, foreground = 0;
    long motion_masks = 0, motion_pixels = 0, shadow_lawn = 0, shadow_pixels = 0;
    for (int f = kWarmup; f < kWarmup + kDetected; ++f) {
      ASSERT_TRUE(video.read(frame)) << "frame " << f;
      const auto masks = detector.Detect(0, frame, frame_t(f));
      int pedestrians = 0;
      for (const auto& m : masks) {
        EXPECT_EQ(m.step, 1);
        if (m.source == InstanceMask::kShadow) continue;
        ++motion_masks;
        motion_pixels += m.area();
        largest = std::max(largest, m.area());
        if (m.area() >= kPedestrianMin && m.area() <= kPedestrianMax) {
          ++pedestrians;
          upright += m.bbox().height > m.bbox().width;
        }
      }
      fewest = std::min(fewest, pedestrians);
      most = std::max(most, pedestrians);
      pedestrian_blobs += pedestrians;
      const cv::Mat& fg = detector.foreground(0);
      foreground += cv::countNonZero(fg);
      lawn += cv::countNonZero(fg(kLawn));
      facade += cv::countNonZero(fg(kFacade));
      if (shadow_masks) {
        const cv::Mat& shadows = detector.shadows(0);
        shadow_pixels += cv::countNonZero(shadows);
        shadow_lawn += cv::countNonZero(shadows(kLawn));
      }
    }
    const double per_frame = double(pedestrian_blobs) / kDetected;
    const double upright_fraction = double(upright) / double(pedestrian_blobs);
    const double lawn_fraction = double(lawn) / (double(kLawn.area()) * kDetected);
    const double facade_fraction = double(facade) / (double(kFacade.area()) * kDetected);
    const double frame_fraction = double(foreground) / (768.0 * 576 * kDetected);
    std::printf(
        "vtest frames %d..%d, weak threshold %g, shadow masks %d, join %g, ghost %d: "
        "pedestrian-size "
        "blobs per frame %.2f (fewest %d, most %d, %.3f taller than wide), largest blob %d px, "
        "foreground %.5f of the frame, %.6f of the lawn, %.6f of the facade\n",
        kWarmup, kWarmup + kDetected - 1, weak, shadow_masks ? 1 : 0, join_share, ghost,
        per_frame, fewest, most, upright_fraction, largest,
        frame_fraction, lawn_fraction, facade_fraction);
    if (!shadow_masks) {
      motion_checksum[weak] = {motion_masks, motion_pixels};
    } else {
      if (ghost > 0) {
        std::printf("  ghost test: %ld ghost pixels, motion masks %ld (%ld pixels) against %ld "
                    "(%ld) without it\n",
                    detector.ghost_pixels(0), motion_masks, motion_pixels,
                    motion_checksum.at(weak).first, motion_checksum.at(weak).second);
        // A few hundred pixels learnt (the models then differ a little from frame to frame):
        // the people's masks about the same.
        EXPECT_LT(detector.ghost_pixels(0), 5000);
        EXPECT_NEAR(motion_pixels, motion_checksum.at(weak).second,
                    0.02 * motion_checksum.at(weak).second);
      } else if (join_share == 0) {
        EXPECT_EQ(motion_checksum.at(weak), std::make_pair(motion_masks, motion_pixels));
      } else {  // the joined patches add to the people's masks, a few percent
        EXPECT_GE(motion_pixels, motion_checksum.at(weak).second);
        EXPECT_LE(motion_pixels, 1.1 * motion_checksum.at(weak).second);
      }
      const double shadow_fraction = double(shadow_pixels) / (768.0 * 576 * kDetected);
      const double shadow_lawn_fraction = double(shadow_lawn) / (double(kLawn.area()) * kDetected);
      std::printf("  shadow masks: %.5f of the frame, %.6f of the lawn\n", shadow_fraction,
                  shadow_lawn_fraction);
      EXPECT_LT(shadow_lawn_fraction, 1e-3);
      EXPECT_LT(shadow_fraction, 0.03);
    }
    // Five to eight people are on the square in these frames; some walk in pairs and merge.
    EXPECT_GE(fewest, 1);
    EXPECT_GE(per_frame, 4.0);
    EXPECT_LE(most, 12);
    // People are upright: their blobs are taller than wide (pairs side by side may not be).
    EXPECT_GE(upright_fraction, 0.8);
    // No blob grows to a crowd or a lighting change.
    EXPECT_LE(largest, 2 * kPedestrianMax);
    // Static background: almost no foreground.
    EXPECT_LT(lawn_fraction, 1e-4);
    EXPECT_LT(facade_fraction, 1e-3);
    EXPECT_LT(frame_fraction, 0.03);
  }
}

}  // namespace
}  // namespace aviary
