#include "aviary/detect/motion_detector.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include <opencv2/imgproc.hpp>

#include "aviary/util/error.h"

namespace aviary {
namespace {

// A disc of radius `radius` around (cx, cy) as a dense mask, via connected components.
InstanceMask DiscMask(int width, int height, cv::Point centre, int radius) {
  cv::Mat image = cv::Mat::zeros(height, width, CV_8UC1);
  cv::circle(image, centre, radius, 255, cv::FILLED);
  cv::Mat labels, stats, centroids;
  cv::connectedComponentsWithStats(image, labels, stats, centroids, 8, CV_32S);
  auto masks = MasksFromLabels(labels, stats, 1, camera_t(0), frame_t(0));
  EXPECT_EQ(masks.size(), 1u);
  return masks.at(0);
}

// Sets each pixel of *image to `value` with probability `density`, then dilates the image by
// a 3x3 square when `dilate` (specks grown into blobs).
void AddSpecks(double density, std::uint8_t value, bool dilate, std::mt19937& rng,
               cv::Mat* image) {
  std::uniform_real_distribution<double> unit(0, 1);
  for (int r = 0; r < image->rows; ++r) {
    for (int c = 0; c < image->cols; ++c) {
      if (unit(rng) < density) image->at<std::uint8_t>(r, c) = value;
    }
  }
  if (dilate) cv::dilate(*image, *image, cv::Mat());
}

// Adds Gaussian noise of standard deviation `sigma` (OpenCV's generator) to every channel of
// a CV_8UC3 image, saturated: a camera's noise.
void AddNoise(double sigma, cv::Mat* image) {
  cv::Mat noise(image->size(), CV_16SC3), noisy;
  cv::randn(noise, 0, sigma);
  image->convertTo(noisy, CV_16SC3);
  noisy += noise;
  noisy.convertTo(*image, CV_8UC3);
}

// LabelComponents picks OpenCV's block-based algorithm for speed; the masks' order follows its
// labels, so they must be OpenCV's default labels (and stats, centroids) exactly: random masks
// of odd and even sizes, sparse to dense, specks and dilated blobs.
TEST(LabelComponents, SameLabelsStatsAndCentroidsAsOpenCvsDefault) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> side(3, 160);
  std::uniform_real_distribution<double> unit(0, 1);
  int components = 0;
  for (int trial = 0; trial < 200; ++trial) {
    cv::Mat image = cv::Mat::zeros(side(rng), side(rng), CV_8UC1);
    AddSpecks(0.6 * unit(rng), 255, trial % 3 == 0, rng, &image);
    cv::Mat labels, stats, centroids, their_labels, their_stats, their_centroids;
    const int n = LabelComponents(image, &labels, &stats, &centroids);
    ASSERT_EQ(n, cv::connectedComponentsWithStats(image, their_labels, their_stats,
                                                  their_centroids, 8, CV_32S));
    ASSERT_EQ(cv::countNonZero(labels != their_labels), 0) << "trial " << trial;
    ASSERT_EQ(cv::countNonZero(stats != their_stats), 0) << "trial " << trial;
    ASSERT_EQ(cv::norm(centroids, their_centroids, cv::NORM_INF), 0) << "trial " << trial;
    components += n - 1;
  }
  EXPECT_GT(components, 1000);
}

// The run-based components against the label image's: the same masks, runs and order, on
// random images from one pixel to a frame's size (where OpenCV labels in parallel stripes),
// sparse and dense, at several least areas.
TEST(ComponentMasks, SameMasksInTheSameOrderAsTheLabelImages) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> side(1, 160);
  std::uniform_real_distribution<double> unit(0, 1);
  long masks_seen = 0;
  for (int trial = 0; trial < 240; ++trial) {
    const bool frame_sized = trial % 20 == 0;
    cv::Mat image = cv::Mat::zeros(frame_sized ? 600 : side(rng), frame_sized ? 961 : side(rng),
                                   CV_8UC1);
    if (frame_sized) {  // blobs and specks on an empty frame, as the detector's masks
      for (int b = 0; b < 60; ++b) {
        const cv::Point centre(static_cast<int>(unit(rng) * image.cols),
                               static_cast<int>(unit(rng) * image.rows));
        cv::ellipse(image, centre, cv::Size(1 + static_cast<int>(unit(rng) * 25),
                                            1 + static_cast<int>(unit(rng) * 12)),
                    unit(rng) * 180, 0, 360, cv::Scalar(255), cv::FILLED);
      }
    }
    AddSpecks((trial % 2 ? 0.6 : 0.08) * unit(rng), trial % 5 == 0 ? 1 : 255, trial % 3 == 0,
              rng, &image);
    cv::Mat labels, stats, centroids;
    LabelComponents(image, &labels, &stats, &centroids);
    for (const int min_area : {1, 12}) {
      const auto theirs = MasksFromLabels(labels, stats, min_area, camera_t(3), frame_t(9));
      const auto ours = ComponentMasks(image, min_area, camera_t(3), frame_t(9));
      ASSERT_EQ(ours.size(), theirs.size()) << "trial " << trial;
      for (std::size_t m = 0; m < ours.size(); ++m) {
        ASSERT_EQ(ours[m].runs, theirs[m].runs) << "trial " << trial << " mask " << m;
        EXPECT_EQ(ours[m].camera, camera_t(3));
        EXPECT_EQ(ours[m].frame, frame_t(9));
        EXPECT_EQ(ours[m].step, 1);
      }
      masks_seen += static_cast<long>(ours.size());
    }
  }
  EXPECT_GT(masks_seen, 5000);
  EXPECT_TRUE(ComponentMasks(cv::Mat::zeros(5, 7, CV_8UC1), 1, camera_t(0), frame_t(0)).empty());
}

TEST(MotionDetector, PixelCapSubsamplesOnAGridSpreadOverTheBlob) {
  const InstanceMask full = DiscMask(200, 200, {100, 100}, 56);  // pi 56^2: about 9850 px
  ASSERT_NEAR(full.area(), 10000, 300);
  cv::Mat inside = cv::Mat::zeros(200, 200, CV_8UC1);
  for (const auto& run : full.runs) inside.row(run.row).colRange(run.col_begin, run.col_end) = 1;

  InstanceMask capped = full;
  CapMaskPixels(&capped, 2000);
  EXPECT_LE(capped.area(), 2000);
  EXPECT_EQ(capped.step, 3);  // sqrt(9850 / 2000) rounded up
  EXPECT_NEAR(capped.area(), full.area() / 9.0, 0.05 * full.area() / 9.0);
  int quadrant[2][2] = {};
  for (const auto& run : capped.runs) {
    ASSERT_EQ(run.col_end, run.col_begin + 1);
    EXPECT_EQ(run.row % 3, 0);
    EXPECT_EQ(run.col_begin % 3, 0);
    EXPECT_EQ(inside.at<std::uint8_t>(run.row, run.col_begin), 1) << "outside the blob";
    ++quadrant[run.row >= 100][run.col_begin >= 100];
  }
  // Spread over the blob: every quadrant has about a quarter of the kept pixels, and the
  // kept pixels reach within a grid step of the blob's edges.
  for (auto& row : quadrant) {
    for (int count : row) EXPECT_NEAR(count, capped.area() / 4.0, 0.05 * capped.area());
  }
  const cv::Rect a = full.bbox(), b = capped.bbox();
  EXPECT_LE(b.x - a.x, 3);
  EXPECT_LE(b.y - a.y, 3);
  EXPECT_LE((a.x + a.width) - (b.x + b.width), 3);
  EXPECT_LE((a.y + a.height) - (b.y + b.height), 3);

  InstanceMask small = DiscMask(200, 200, {50, 50}, 10);
  const InstanceMask before = small;
  CapMaskPixels(&small, 2000);
  EXPECT_EQ(small, before);  // under the cap: untouched
}

// A static textured background with camera noise, a static disc present from the first frame
// and a bright disc moving across the image.
class SyntheticVideo {
 public:
  explicit SyntheticVideo(unsigned seed) : rng_(seed), background_(120, 160, CV_8UC3) {
    cv::randu(background_, 40, 140);
    cv::GaussianBlur(background_, background_, cv::Size(5, 5), 1.5);
    cv::circle(background_, static_centre_, 8, cv::Scalar(230, 230, 230), cv::FILLED);
  }
  cv::Point moving_centre(int frame) const { return {20 + frame % 120, 40 + (frame / 120) % 40}; }
  cv::Point static_centre() const { return static_centre_; }
  cv::Mat Frame(int frame) {
    cv::Mat image = background_.clone();
    cv::circle(image, moving_centre(frame), 7, cv::Scalar(250, 250, 250), cv::FILLED);
    cv::Mat noise(image.size(), CV_16SC3);
    cv::randn(noise, 0, 3);
    cv::Mat noisy;
    image.convertTo(noisy, CV_16SC3);
    noisy += noise;
    noisy.convertTo(image, CV_8UC3);
    return image;
  }

 private:
  std::mt19937 rng_;
  cv::Mat background_;
  cv::Point static_centre_{120, 90};
};

TEST(MotionDetector, FindsTheMovingDiscAfterPrerollNotTheStaticOne) {
  cv::theRNG().state = 12345;  // the noise above draws from OpenCV's generator
  SyntheticVideo video(1);
  MotionDetectorOptions options;
  MotionDetector detector(options, 1);
  const int preroll = 60;
  for (int f = 0; f < preroll; ++f) detector.Learn(0, video.Frame(f));
  int frames_found = 0;
  for (int f = preroll; f < preroll + 20; ++f) {
    const auto masks = detector.Detect(0, video.Frame(f), frame_t(f));
    // Exactly one instance, on the moving disc (radius 7: about 150 px), none on the static.
    ASSERT_EQ(masks.size(), 1u) << "frame " << f;
    const cv::Rect box = masks[0].bbox();
    const cv::Point c = video.moving_centre(f);
    EXPECT_TRUE(box.contains(c)) << "frame " << f << " box " << box << " centre " << c;
    EXPECT_NEAR(masks[0].area(), CV_PI * 49, 0.35 * CV_PI * 49) << "frame " << f;
    EXPECT_FALSE(box.contains(video.static_centre()));
    EXPECT_EQ(masks[0].frame, frame_t(f));
    EXPECT_EQ(masks[0].source, InstanceMask::kMotion);
    ++frames_found;
  }
  EXPECT_EQ(frames_found, 20);
  const cv::Mat& foreground = detector.foreground(0);
  EXPECT_EQ(foreground.at<std::uint8_t>(video.static_centre()), 0);
}

TEST(MotionDetector, ShadowPixelsAreNotForeground) {
  // A background that darkens by 30% in a square: MOG2 calls that a shadow (127), which must
  // give no foreground instance (with shadow masks, one of source shadow; without, none); a
  // bright square at the same place gives a foreground one.
  cv::Mat background(60, 80, CV_8UC1, cv::Scalar(160));
  cv::Mat shadowed = background.clone();
  shadowed(cv::Rect(20, 20, 20, 20)).setTo(112);
  cv::Mat bright = background.clone();
  bright(cv::Rect(20, 20, 20, 20)).setTo(250);
  for (const bool shadow_masks : {false, true}) {
    MotionDetectorOptions options;
    options.shadow_masks = shadow_masks;
    MotionDetector detector(options, 1);
    for (int f = 0; f < 50; ++f) detector.Learn(0, background);
    const auto shadow = detector.Detect(0, shadowed, frame_t(50));
    if (shadow_masks) {
      ASSERT_EQ(shadow.size(), 1u);
      EXPECT_EQ(shadow[0].source, InstanceMask::kShadow);
      EXPECT_NEAR(shadow[0].area(), 400, 8);
    } else {
      EXPECT_TRUE(shadow.empty());
    }
    const auto blob = detector.Detect(0, bright, frame_t(51));
    ASSERT_EQ(blob.size(), 1u);
    EXPECT_EQ(blob[0].source, InstanceMask::kMotion);
  }
}

TEST(MotionDetector, ColourKeepsADarkBirdThatGreyTakesForAShadow) {
  // A brown square (BGR 40, 70, 110: grey 79) over a green wall (60, 160, 70: grey 122), ratio
  // 0.65 in grey. On one channel MOG2's shadow test has no colour to check and calls it a
  // shadow; on BGR its colour is far from a darkened green. A real shadow (the wall at 0.6 of
  // its light, same hue) stays a shadow in both.
  const cv::Mat wall(60, 80, CV_8UC3, cv::Scalar(60, 160, 70));
  cv::Mat bird = wall.clone(), shadow = wall.clone();
  bird(cv::Rect(20, 20, 20, 20)).setTo(cv::Scalar(40, 70, 110));
  shadow(cv::Rect(20, 20, 20, 20)).setTo(cv::Scalar(36, 96, 42));
  for (const bool colour : {false, true}) {
    MotionDetectorOptions options;
    options.colour = colour;
    options.shadow_masks = false;  // what MOG2 labels shadow is dropped
    MotionDetector detector(options, 1);
    for (int f = 0; f < 50; ++f) detector.Learn(0, wall);
    EXPECT_TRUE(detector.Detect(0, shadow, frame_t(50)).empty()) << "colour " << colour;
    const auto masks = detector.Detect(0, bird, frame_t(51));
    if (!colour) {
      EXPECT_TRUE(masks.empty()) << "grey: the dark bird is a shadow";
    } else {
      ASSERT_EQ(masks.size(), 1u);
      EXPECT_NEAR(masks[0].area(), 400, 40);
    }
  }
}

// A bright square with its shadow (the wall at 0.6 of its light) beside it, touching, and a
// second "shadow" far from both (a camouflaged bird: a darker version of the wall). By
// default the shadows are dropped; with shadow masks they come out as masks of their own,
// source shadow, while the foreground mask stays the same; together they cover what
// --no-shadow-detection finds, less the one-pixel seam between blob and shadow.
TEST(MotionDetector, ShadowMasksKeepShadowsApartFromTheBlobs) {
  const cv::Scalar wall(60, 160, 70), shade(36, 96, 42);
  const cv::Mat background(80, 120, CV_8UC3, wall);
  cv::Mat frame = background.clone();
  frame(cv::Rect(20, 20, 20, 20)).setTo(cv::Scalar(230, 230, 230));  // the blob
  frame(cv::Rect(40, 20, 20, 20)).setTo(shade);                       // its shadow
  frame(cv::Rect(85, 50, 16, 16)).setTo(shade);                       // another "shadow"
  const auto detect = [&](bool shadow_masks, bool detect_shadows) {
    MotionDetectorOptions options;
    options.shadow_masks = shadow_masks;
    options.detect_shadows = detect_shadows;
    MotionDetector detector(options, 1);
    for (int f = 0; f < 50; ++f) detector.Learn(0, background);
    auto masks = detector.Detect(0, frame, frame_t(50));
    if (shadow_masks && detect_shadows) {
      const cv::Mat& shadows = detector.shadows(0);
      EXPECT_EQ(shadows.at<std::uint8_t>(30, 30), 0) << "the blob is not a shadow";
      EXPECT_EQ(shadows.at<std::uint8_t>(30, 50), 255);
      EXPECT_EQ(cv::countNonZero(shadows & detector.foreground(0)), 0);
    }
    return masks;
  };
  const auto by_source = [](const std::vector<InstanceMask>& masks, InstanceMask::Source s) {
    std::vector<InstanceMask> out;
    for (const auto& m : masks) {
      if (m.source == s) out.push_back(m);
    }
    return out;
  };
  const auto dropped = detect(false, true);
  ASSERT_EQ(dropped.size(), 1u);
  EXPECT_NEAR(dropped[0].area(), 400, 8);  // the opening rounds the corners
  const auto apart = detect(true, true);
  const auto motion = by_source(apart, InstanceMask::kMotion);
  ASSERT_EQ(motion.size(), 1u);
  EXPECT_EQ(motion[0], dropped[0]);
  auto shadows = by_source(apart, InstanceMask::kShadow);
  ASSERT_EQ(shadows.size(), 2u);
  std::sort(shadows.begin(), shadows.end(),
            [](const auto& a, const auto& b) { return a.bbox().x < b.bbox().x; });
  EXPECT_NEAR(shadows[0].area(), 400, 40);  // beside the blob, less the seam
  EXPECT_TRUE(shadows[0].bbox().contains({50, 30}));
  EXPECT_NEAR(shadows[1].area(), 256, 8);
  EXPECT_EQ(shadows[1].bbox(), cv::Rect(85, 50, 16, 16));
  EXPECT_EQ(apart.size(), 3u);
  // --no-shadow-detection: blob and shadow one mask, and no shadow masks whatever the option.
  const auto kept = detect(true, false);
  ASSERT_EQ(kept.size(), 2u);
  int total = 0;
  for (const auto& m : kept) total += m.area();
  EXPECT_NEAR(total, 400 + 400 + 256, 12);
  int apart_total = 0;
  for (const auto& m : apart) apart_total += m.area();
  EXPECT_NEAR(apart_total, total, 40);
}

// A camouflaged bird: a 24x24 block that differs from the wall in colour (foreground) with a
// 10x10 patch inside it of darker wall (what MOG2 labels shadow); beside it a bright blob with
// its cast shadow (the wall at 0.6 of its light) touching one side; further on two foreground
// blocks with a darker-wall patch between them (the shadow between two walkers' feet). With
// the join (share 0.5) the inner patch, whose ring lies all on its bird, joins
// it: one foreground mask; the cast shadow (ring ~0.25 on its blob) stays a shadow mask, and
// so does the patch between the two blocks (its ring lies on two components), which stay
// two masks. Off (0, the default), the bird is a foreground ring and a shadow mask.
TEST(MotionDetector, EnclosedShadowPatchesJoinTheirBirdCastShadowsDoNot) {
  const cv::Scalar wall(60, 160, 70), shade(36, 96, 42), brown(40, 70, 110);
  const cv::Mat background(80, 200, CV_8UC3, wall);
  cv::Mat frame = background.clone();
  frame(cv::Rect(10, 20, 24, 24)).setTo(brown);
  frame(cv::Rect(17, 27, 10, 10)).setTo(shade);
  frame(cv::Rect(70, 20, 20, 20)).setTo(cv::Scalar(230, 230, 230));  // a blob
  frame(cv::Rect(90, 20, 20, 20)).setTo(shade);                       // its shadow
  frame(cv::Rect(140, 20, 10, 24)).setTo(brown);                      // two walkers
  frame(cv::Rect(150, 20, 8, 24)).setTo(shade);
  frame(cv::Rect(158, 20, 10, 24)).setTo(brown);
  const auto detect = [&](double share) {
    MotionDetectorOptions options;
    options.shadow_join_share = share;
    MotionDetector detector(options, 1);
    for (int f = 0; f < 50; ++f) detector.Learn(0, background);
    return detector.Detect(0, frame, frame_t(50));
  };
  struct Count {
    int motion = 0, shadow = 0, motion_area = 0;
  };
  const auto count = [](const std::vector<InstanceMask>& masks, int x0, int x1) {
    Count c;
    for (const auto& m : masks) {
      if (m.bbox().x < x0 || m.bbox().x >= x1) continue;
      if (m.source == InstanceMask::kShadow) {
        ++c.shadow;
      } else {
        ++c.motion;
        c.motion_area += m.area();
      }
    }
    return c;
  };
  const auto joined = detect(0.5);
  const Count bird = count(joined, 0, 50), cast = count(joined, 50, 130),
              walkers = count(joined, 130, 200);
  EXPECT_EQ(bird.motion, 1);
  EXPECT_EQ(bird.shadow, 0);
  EXPECT_NEAR(bird.motion_area, 24 * 24, 24);  // the opening rounds the corners
  EXPECT_EQ(cast.motion, 1);
  EXPECT_EQ(cast.shadow, 1);
  EXPECT_EQ(walkers.motion, 2);
  EXPECT_EQ(walkers.shadow, 1);

  const auto apart = detect(MotionDetectorOptions{}.shadow_join_share);  // off
  const Count bird_apart = count(apart, 0, 50);
  EXPECT_EQ(bird_apart.motion, 1);
  EXPECT_EQ(bird_apart.shadow, 1);
  EXPECT_NEAR(bird_apart.motion_area, 24 * 24 - 100, 40);
  // A share of 0.2 takes the cast shadow too: the rule is the share, not the touch.
  const Count eager = count(detect(0.2), 50, 130);
  EXPECT_EQ(eager.motion, 1);
  EXPECT_EQ(eager.shadow, 0);
}

// Two discs of radius 8 move over a noisy grey background: a faint one (12 grey levels above
// it in each channel, under the strict model's threshold) with a bright core of radius 3, and
// a faint one without a core. The strict model sees the core only; with hysteresis the cored
// disc comes out whole (the weak model's extent), the coreless one still not at all (the weak
// model alone, at the same threshold, does find it), and nothing else makes a mask.
TEST(MotionDetector, HysteresisGrowsTheStrictSeedsOverTheFaintBody) {
  const auto frame = [](int f) {
    cv::Mat image(120, 200, CV_8UC3, cv::Scalar(110, 115, 120));
    const cv::Point cored(30 + f, 40), coreless(30 + f, 85);
    cv::circle(image, cored, 8, cv::Scalar(122, 127, 132), cv::FILLED);
    cv::circle(image, cored, 3, cv::Scalar(220, 220, 220), cv::FILLED);
    cv::circle(image, coreless, 8, cv::Scalar(122, 127, 132), cv::FILLED);
    AddNoise(2, &image);
    return image;
  };
  struct Result {
    double cored_area = 0, coreless_area = 0;  // mean over the frames, of masks on each disc
    int other_masks = 0;                       // masks on neither disc
  };
  const auto run = [&](double strict, double weak) {
    cv::theRNG().state = 777;
    MotionDetectorOptions options;
    options.var_threshold = strict;
    options.weak_var_threshold = weak;
    MotionDetector detector(options, 1);
    for (int f = 0; f < 60; ++f) detector.Learn(0, frame(-100));  // discs off the image
    Result result;
    const int frames = 30;
    for (int f = 0; f < frames; ++f) {
      for (const auto& mask : detector.Detect(0, frame(f), frame_t(f))) {
        const cv::Rect box = mask.bbox();
        if (box.contains({30 + f, 40})) {
          result.cored_area += double(mask.area()) / frames;
        } else if (box.contains({30 + f, 85})) {
          result.coreless_area += double(mask.area()) / frames;
        } else {
          ++result.other_masks;
        }
      }
    }
    return result;
  };
  const double disc = CV_PI * 64, core = CV_PI * 9;
  const Result strict = run(64, 0);
  EXPECT_NEAR(strict.cored_area, core, 0.5 * core);
  EXPECT_EQ(strict.coreless_area, 0);
  const Result hysteresis = run(64, 9);
  EXPECT_NEAR(hysteresis.cored_area, disc, 0.2 * disc);
  EXPECT_EQ(hysteresis.coreless_area, 0);
  EXPECT_EQ(hysteresis.other_masks, 0);
  const Result weak_alone = run(9, 0);
  EXPECT_NEAR(weak_alone.coreless_area, disc, 0.2 * disc);
}

TEST(UpscaleMask, EachPixelBecomesItsBlockClippedToTheImage) {
  InstanceMask mask;
  mask.runs = {{0, 0, 1}, {0, 2, 3}, {2, 4, 5}};  // two runs in a row, then one on the edge
  UpscaleMask(&mask, 2, cv::Size(9, 5));  // blocks beyond a 9x5 frame clipped: row 5, col 9
  const std::vector<MaskRun> want = {{0, 0, 2}, {0, 4, 6}, {1, 0, 2}, {1, 4, 6}, {4, 8, 9}};
  EXPECT_EQ(mask.runs, want);
  InstanceMask same = mask;
  UpscaleMask(&same, 1, cv::Size(9, 5));
  EXPECT_EQ(same, mask);
}

// --motion-downscale 2: the disc is found where it is, in the frame's pixels, as one mask
// whose area is the disc's (its outline to the nearest 2x2 block), and not the static disc.
TEST(MotionDetector, DownscaledFindsTheMovingDiscInFramePixels) {
  cv::theRNG().state = 12345;
  SyntheticVideo video(1);
  MotionDetectorOptions options;
  options.downscale = 2;
  MotionDetector detector(options, 1);
  for (int f = 0; f < 60; ++f) detector.Learn(0, video.Frame(f));
  for (int f = 60; f < 80; ++f) {
    const cv::Mat image = video.Frame(f);
    const auto masks = detector.Detect(0, image, frame_t(f));
    ASSERT_EQ(masks.size(), 1u) << "frame " << f;
    const cv::Rect box = masks[0].bbox();
    EXPECT_TRUE(box.contains(video.moving_centre(f))) << "frame " << f << " box " << box;
    EXPECT_FALSE(box.contains(video.static_centre()));
    EXPECT_NEAR(masks[0].area(), CV_PI * 49, 0.35 * CV_PI * 49) << "frame " << f;
    EXPECT_EQ(box.x % 2 + box.y % 2 + box.width % 2 + box.height % 2, 0) << box;  // 2x2 blocks
    EXPECT_TRUE((box & cv::Rect(0, 0, image.cols, image.rows)) == box);
    EXPECT_EQ(detector.foreground(0).size(), cv::Size(image.cols / 2, image.rows / 2));
  }
}

// A bird that sat from the first frame (so the model learnt it) flies off at frame 300; another
// lands at frame 280 and stays. The seat the first leaves is a ghost: foreground for tens of
// frames without --ghost-still-frames, learnt within a few with it; the flying bird and the
// bird that landed are found either way.
TEST(MotionDetector, GhostsOfTakeOffsAreLearntLandedBirdsStay) {
  const cv::Point seat(60, 80), landing(170, 80);
  const int take_off = 300, lands = 280;
  cv::Mat background(140, 240, CV_8UC3);
  cv::theRNG().state = 4242;
  cv::randu(background, 60, 140);
  cv::GaussianBlur(background, background, cv::Size(9, 9), 3);
  const auto flier = [&](int f) {
    return cv::Point(seat.x + 3 * (f - take_off), seat.y - (f - take_off));
  };
  const auto frame = [&](int f) {
    cv::Mat image = background.clone();
    const cv::Point at = f < take_off ? seat : flier(f);
    cv::circle(image, at, 8, cv::Scalar(20, 30, 25), cv::FILLED);
    if (f >= lands) cv::circle(image, landing, 8, cv::Scalar(30, 20, 40), cv::FILLED);
    AddNoise(2, &image);
    return image;
  };
  const auto covers = [](const std::vector<InstanceMask>& masks, cv::Point p) {
    for (const auto& mask : masks) {
      for (const auto& run : mask.runs) {
        if (run.row == p.y && run.col_begin <= p.x && p.x < run.col_end) return true;
      }
    }
    return false;
  };
  // The third and fourth without hysteresis (OpenCV's MOG2 without the ghost test,
  // DualThresholdMog2 with it); the last takes every still component for a ghost (an edge
  // ratio no outline fails).
  struct Setting {
    int still;
    double ratio, weak;
  };
  for (const auto& [still, ratio, weak] : {Setting{0, 2, 9}, Setting{4, 2, 9}, Setting{0, 2, 0},
                                           Setting{4, 2, 0}, Setting{4, 1e-3, 9}}) {
    SCOPED_TRACE(::testing::Message() << "--ghost-still-frames " << still << " --ghost-edge-ratio "
                                      << ratio << " --weak-var-threshold " << weak);
    MotionDetectorOptions options;
    options.ghost_still_frames = still;
    options.ghost_edge_ratio = ratio;
    options.weak_var_threshold = weak;
    MotionDetector detector(options, 1);
    for (int f = 0; f < 270; ++f) detector.Learn(0, frame(f));
    int seat_masked = 0, flier_found = 0, landed_found = 0;
    for (int f = 270; f < 345; ++f) {
      const auto masks = detector.Detect(0, frame(f), frame_t(f));
      if (f < take_off) {
        EXPECT_FALSE(covers(masks, seat)) << "frame " << f;  // the sitting bird was learnt
      }
      // The flier's disc leaves the seat's centre at take_off + 3; the ghost test needs it
      // unchanged for 4 frames more.
      if (f >= take_off + 8) {
        seat_masked += covers(masks, seat);
        flier_found += covers(masks, flier(f));
      }
      if (f >= lands + 5 && f < lands + 40) landed_found += covers(masks, landing);
    }
    // 37 frames from take_off + 8 to 344: the ghost on all of them without the option (the
    // bird's mode keeps the background's share for about 50 frames), on none with it.
    EXPECT_EQ(seat_masked, still == 0 ? 37 : 0);
    EXPECT_EQ(flier_found, 37);
    if (still == 0) {
      EXPECT_EQ(landed_found, 35);
      EXPECT_EQ(detector.ghost_pixels(0), 0);
    } else if (ratio > 1) {
      // The landed bird is still too, but its edges are the frame's: it stays. The ghost is
      // about the seat's disc (201 pixels) and no more.
      EXPECT_EQ(landed_found, 35);
      EXPECT_GT(detector.ghost_pixels(0), 100);
      EXPECT_LT(detector.ghost_pixels(0), 320);
    } else {
      EXPECT_EQ(landed_found, 0);  // without the edge test it is learnt as well
      EXPECT_GT(detector.ghost_pixels(0), 320);
    }
  }
}

TEST(MotionDetector, BadOptionsNameTheFlag) {
  // Each option set to `value` must be refused with a message naming `flag`.
  const auto expect_refused = [](auto field, double value, const char* flag) {
    MotionDetectorOptions bad;
    bad.*field = value;
    try {
      MotionDetector detector(bad, 1);
      ADD_FAILURE() << flag << " " << value;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(flag));
    }
  };
  expect_refused(&MotionDetectorOptions::max_pixels, 0, "--max-pixels");
  for (const double weak : {-1.0, 64.0, 100.0}) {
    expect_refused(&MotionDetectorOptions::weak_var_threshold, weak, "--weak-var-threshold");
  }
  for (const double share : {-0.1, 1.5, std::nan("")}) {
    expect_refused(&MotionDetectorOptions::shadow_join_share, share, "--shadow-join-share");
  }
  for (const int downscale : {0, 9}) {
    expect_refused(&MotionDetectorOptions::downscale, downscale, "--motion-downscale");
  }
  for (const int still : {-1, 101}) {
    expect_refused(&MotionDetectorOptions::ghost_still_frames, still, "--ghost-still-frames");
  }
  for (const double ratio : {0.0, -1.0, std::nan("")}) {
    expect_refused(&MotionDetectorOptions::ghost_edge_ratio, ratio, "--ghost-edge-ratio");
  }
  // A frame too small for the factor is refused when it comes, naming the flag.
  MotionDetectorOptions eight;
  eight.downscale = 8;
  MotionDetector detector(eight, 1);
  try {
    detector.Learn(0, cv::Mat(6, 40, CV_8UC3, cv::Scalar::all(0)));
    ADD_FAILURE() << "a 40x6 frame at --motion-downscale 8";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("--motion-downscale 8"));
  }
}

}  // namespace
}  // namespace aviary
