#include "aviary/detect/held_masks.h"

#include <cmath>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "aviary/detect/detect_recording.h"
#include "aviary/detect/fusion.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

// A filled disc as a mask (the motion detector's output for a round blob).
InstanceMask Disc(cv::Point centre, int radius,
                  InstanceMask::Source source = InstanceMask::kMotion) {
  cv::Mat canvas = cv::Mat::zeros(100, 200, CV_8UC1);
  cv::circle(canvas, centre, radius, cv::Scalar(255), cv::FILLED);
  InstanceMask mask;
  mask.source = source;
  for (int r = 0; r < canvas.rows; ++r) {
    int c = 0;
    while (c < canvas.cols) {
      if (canvas.at<uchar>(r, c) == 0) {
        ++c;
        continue;
      }
      const int begin = c;
      while (c < canvas.cols && canvas.at<uchar>(r, c) != 0) ++c;
      mask.runs.push_back({r, begin, c});
    }
  }
  return mask;
}

cv::Mat Background() {
  cv::Mat image(100, 200, CV_8UC3);
  cv::theRNG().state = 7;
  cv::randu(image, 60, 120);
  return image;
}

HeldMaskOptions Options() {
  HeldMaskOptions o;
  o.still_frames = 5;
  o.change = 10;
  o.change_frames = 3;
  return o;
}

// A bird flies in from the left, lands at (120, 50) and sits; background subtraction sees it
// for 15 frames after it landed, then (as MOG2 learns it) nothing. Its mask is held from the
// fifth still frame on, stays held while the pixels stay, and is let go three frames after
// the bird leaves.
TEST(HeldMasks, ABirdThatLandedIsHeldUntilItLeaves) {
  HeldMasks memory(Options());
  const cv::Mat empty = Background();
  cv::Mat sitting = empty.clone();
  cv::circle(sitting, {120, 50}, 6, cv::Scalar(20, 30, 200), cv::FILLED);
  long frame = 0;
  for (int x = 20; x < 120; x += 5, ++frame) {  // flying: moving masks, nothing held
    cv::Mat image = empty.clone();
    cv::circle(image, {x, 50}, 6, cv::Scalar(20, 30, 200), cv::FILLED);
    EXPECT_TRUE(memory.Update({Disc({x, 50}, 6)}, image, frame_t(frame)).empty()) << x;
  }
  for (int i = 0; i < 15; ++i, ++frame) {  // landed, still seen
    const auto held = memory.Update({Disc({120, 50}, 6)}, sitting, frame_t(frame));
    // The fifth still frame is the sixth frame at the spot (the first one is the arrival).
    ASSERT_EQ(held.size(), i >= 5 ? 1u : 0u) << i;
    if (!held.empty()) {
      EXPECT_EQ(held[0].source, InstanceMask::kHeld);
      EXPECT_EQ(held[0].frame, frame_t(frame));
      EXPECT_EQ(held[0].runs, Disc({120, 50}, 6).runs);
    }
  }
  EXPECT_EQ(memory.taken(), 1);
  for (int i = 0; i < 300; ++i, ++frame) {  // learnt as background: no motion mask
    cv::Mat image = sitting.clone();
    image += cv::Scalar::all(i / 60);  // slow light drift, 5 grey levels over the 300 frames
    ASSERT_EQ(memory.Update({}, image, frame_t(frame)).size(), 1u) << i;
  }
  // It flies off: the held pixels are the perch again; let go on the third changed frame.
  for (int i = 0; i < 3; ++i, ++frame) {
    EXPECT_EQ(memory.Update({Disc({130 + 5 * i, 50}, 6)}, empty, frame_t(frame)).size(),
              i < 2 ? 1u : 0u)
        << i;
  }
  EXPECT_EQ(memory.taken(), 1);
  EXPECT_EQ(memory.dropped(), 1);
}

// What appears where it stays (the perch a departing bird uncovers, a lighting change) has
// not travelled and is never held; a still mask of source other than motion is ignored.
TEST(HeldMasks, AMaskThatNeverTravelledIsNotHeld) {
  HeldMasks memory(Options());
  const cv::Mat image = Background();
  for (int f = 0; f < 50; ++f) {
    EXPECT_TRUE(memory
                    .Update({Disc({60, 40}, 7), Disc({150, 60}, 7, InstanceMask::kShadow)}, image,
                            frame_t(f))
                    .empty());
  }
  EXPECT_EQ(memory.taken(), 0);
  // A short shuffle (2 pixels, under the mask's own size of 12) is not a landing either.
  HeldMasks shuffle(Options());
  for (int f = 0; f < 50; ++f) {
    EXPECT_TRUE(shuffle.Update({Disc({60 + std::min(f, 2), 40}, 7)}, image, frame_t(f)).empty());
  }
  // A blob that creeps (a quarter pixel a frame: 50 pixels in all, four times its size) has
  // not come from elsewhere in the frames before it stopped.
  HeldMasks creep(Options());
  for (int f = 0; f < 240; ++f) {
    EXPECT_TRUE(creep.Update({Disc({20 + std::min(f, 200) / 4, 40}, 7)}, image, frame_t(f)).empty())
        << f;
  }
  // A bird leaving a seat where it had become background: its blob (bird and uncovered seat,
  // one mask) came from elsewhere; when the seat is left behind as a smaller mask nearest to
  // the blob's last place it continues the blob's track, but not its travel: not held. A mask
  // that only shrinks by a quarter (a bird folding its wings) keeps it and is held.
  for (const int radius : {8, 12}) {
    HeldMasks seat(Options());
    long taken = 0;
    for (int f = 0; f < 60; ++f) {
      const int x = 20 + 5 * std::min(f, 20);
      const InstanceMask m = f <= 20 ? Disc({x, 50}, 14) : Disc({x, 50}, radius);
      taken += !seat.Update({m}, image, frame_t(f)).empty();
    }
    EXPECT_EQ(taken > 0, radius == 12) << radius;
  }
  // A thin strip that crept along and stays (the edge of a pole's shadow) is not bird-like.
  HeldMasks strip(Options());
  for (int f = 0; f < 50; ++f) {
    InstanceMask edge;
    const int x = 20 + 2 * std::min(f, 20);
    for (int r = 10; r < 70; ++r) edge.runs.push_back({r, x, x + 2});
    EXPECT_TRUE(strip.Update({edge}, image, frame_t(f)).empty()) << f;
  }
  // Off by default.
  HeldMasks off(HeldMaskOptions{});
  for (int f = 0; f < 30; ++f) {
    EXPECT_TRUE(off.Update({Disc({5 + 5 * std::min(f, 10), 40}, 7)}, image, frame_t(f)).empty());
  }
}

TEST(HeldMasks, TheLargerOfAHeldAndAMotionMaskIsKept) {
  const InstanceMask held = Disc({50, 50}, 8, InstanceMask::kHeld);
  // What is left of both lists, motion masks first.
  const auto settle = [](std::vector<InstanceMask> motion, std::vector<InstanceMask> held) {
    SettleHeldOverlaps(&motion, &held, 0.5);
    motion.insert(motion.end(), held.begin(), held.end());
    return motion;
  };
  // The landed bird fading into the background: a smaller motion mask inside the held one.
  auto out = settle({Disc({50, 50}, 4)}, {held});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].source, InstanceMask::kHeld);
  // A larger bird flying in front of it.
  out = settle({Disc({52, 50}, 12)}, {held});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].source, InstanceMask::kMotion);
  // Apart, both; a shadow mask is not compared.
  out = settle({Disc({150, 50}, 8), Disc({50, 50}, 4, InstanceMask::kShadow)}, {held});
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2].source, InstanceMask::kHeld);
  // After the fusion, a held mask is added only where no CNN (or motion) mask has the bird.
  std::vector<InstanceMask> fused = {Disc({50, 50}, 10, InstanceMask::kCnn)};
  AddHeldMasks(&fused, {held, Disc({150, 50}, 30, InstanceMask::kHeld)}, 0.5, 500);
  ASSERT_EQ(fused.size(), 2u);
  EXPECT_EQ(fused[1].source, InstanceMask::kHeld);
  EXPECT_NEAR(fused[1].bbox().x, 120, 5);  // the disc at x = 150, not the one under the CNN mask
  EXPECT_GT(fused[1].step, 1);             // capped like every fused mask
}

TEST(HeldMasks, BadOptionsAreNamed) {
  HeldMaskOptions o = Options();
  o.change = 0;
  EXPECT_NE(testing::ErrorOf([&] { HeldMasks m(o); }).find("--hold-change 0"), std::string::npos);
  o = Options();
  o.still_frames = -1;
  EXPECT_NE(testing::ErrorOf([&] { HeldMasks m(o); }).find("--hold-still-frames -1"),
            std::string::npos);
  o = Options();
  o.min_travel = std::nan("");
  EXPECT_NE(testing::ErrorOf([&] { HeldMasks m(o); }).find("--hold-min-travel nan"),
            std::string::npos);
  o = Options();
  o.max_elongation = 0.5;
  EXPECT_NE(testing::ErrorOf([&] { HeldMasks m(o); }).find("--hold-max-elongation 0.5"),
            std::string::npos);
  DetectorOptions d;
  d.hold = Options();
  d.use_motion = false;
  d.segmenter = [] { return std::unique_ptr<InstanceSegmenter>(); };
  EXPECT_NE(testing::ErrorOf([&] { d.Check(); }).find("needs background subtraction"),
            std::string::npos);
}

// Through the frame detector with real background subtraction: a disc flies in and lands on
// a textured background. MOG2 alone loses it about a second and a half after it landed (it
// becomes background); with the memory it is still found 400 frames later, and a few frames
// after it flew off nothing is left where it sat.
TEST(HeldMasks, TheFrameDetectorKeepsALandedBirdBackgroundSubtractionForgot) {
  const cv::Mat empty = Background();
  const cv::Point seat(140, 50);
  const auto frame_at = [&](int f) {
    cv::Mat image = empty.clone();
    cv::Point at = seat;
    if (f < 40) at = {20 + 3 * f, 50};                             // flying in
    if (f >= 500) at = {140 + 6 * (f - 500), 50 - 3 * (f - 500)};  // flying off
    cv::circle(image, at, 6, cv::Scalar(20, 30, 200), cv::FILLED);
    return image;
  };
  const auto run = [&](bool hold, int f_end, std::vector<int>* at_seat) {
    DetectorOptions options;
    options.motion.open_size = 0;
    options.motion.min_area = 4;
    options.motion.weak_var_threshold = 0;
    if (hold) options.hold = Options();
    FrameDetector detector(options, 1);
    for (int f = 0; f < 500; ++f) detector.Learn({empty});  // learning rate 1/500 from here
    for (int f = 0; f < f_end; ++f) {
      const DetectionFrame out = detector.Detect({frame_at(f)}, frame_t(f));
      int n = 0;
      for (const InstanceMask& m : out.views[0]) {
        n += m.source != InstanceMask::kShadow && m.bbox().contains(seat);
      }
      at_seat->push_back(n);
    }
    return detector.held_taken();
  };
  std::vector<int> plain, held;
  EXPECT_EQ(run(false, 520, &plain), 0);
  EXPECT_EQ(run(true, 520, &held), 1);
  // Without the memory: found on landing, lost well before frame 400.
  EXPECT_EQ(plain[50], 1);
  EXPECT_EQ(plain[400], 0);
  // With it: found on every frame from landing to take-off, once (no duplicate with the
  // fading motion mask).
  for (int f = 46; f < 500; ++f) ASSERT_EQ(held[f], 1) << f;
  // Gone within the change frames after take-off (and the seat's own ghost is not held).
  for (int f = 510; f < 520; ++f) EXPECT_EQ(held[f], 0) << f;
}

}  // namespace
}  // namespace aviary
