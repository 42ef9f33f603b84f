// Training on synthetic frames (textured background, still bird-like ellipses), the model
// file's round trip and its errors, and determinism.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <opencv2/imgproc.hpp>

#include "aviary/detect/learned/learned_segmenter.h"
#include "aviary/detect/learned/training.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::ErrorOf;

// Frames of a grey textured wall with a few dark brown ellipses ("birds"), some touching;
// `bars` thin bars of the birds' colour ("perches", not birds) across each frame.
// `centre_sigma` > 0: with the centre head's targets.
std::vector<TrainingImage> SyntheticImages(int count, unsigned seed, int bars = 0,
                                           double centre_sigma = 0) {
  cv::RNG rng(seed);
  std::vector<TrainingImage> images;
  for (int i = 0; i < count; ++i) {
    cv::Mat bgr(64, 96, CV_8UC3), ids = cv::Mat::zeros(64, 96, CV_8UC1);
    cv::randu(bgr, 120, 200);
    cv::GaussianBlur(bgr, bgr, cv::Size(5, 5), 2);
    for (int k = 1; k <= 4; ++k) {
      const cv::Point centre(rng.uniform(8, 88), rng.uniform(8, 56));
      const cv::Size axes(rng.uniform(4, 7), rng.uniform(2, 4));
      cv::ellipse(bgr, centre, axes, rng.uniform(0, 180), 0, 360, cv::Scalar(40, 60, 90), cv::FILLED);
      cv::ellipse(ids, centre, axes, 0, 0, 360, cv::Scalar(k), cv::FILLED);
    }
    for (int k = 0; k < bars; ++k) {  // drawn over the birds: what a bar covers is a bar
      const cv::Point a(rng.uniform(0, 96), rng.uniform(0, 64)), b(rng.uniform(0, 96), rng.uniform(0, 64));
      cv::line(bgr, a, b, cv::Scalar(40, 60, 90), 2);
      cv::line(ids, a, b, cv::Scalar(0), 2);
    }
    TrainingImage image;
    image.bgr = bgr;
    TargetsFromInstances(ids, &image.bird, &image.core);
    if (centre_sigma > 0)
      CentreTargetsFromInstances(ids, centre_sigma, &image.centre, &image.offset);
    image.name = std::to_string(i);
    images.push_back(image);
  }
  return images;
}

TrainOptions SmallOptions() {
  TrainOptions o;
  o.model.widths = {8, 16};
  o.epochs = 4;
  o.steps_per_epoch = 15;
  o.batch = 4;
  o.crop = 32;
  o.lr = 5e-3;
  o.threads = 1;
  o.device = "cpu";
  return o;
}

std::string Bytes(const fs::path& path) { return ReadTextFile(path); }

TEST(LearnedSegmenter, TrainsSavesLoadsAndFindsBirds) {
  testing::TempDir dir;
  const auto train = SyntheticImages(12, 1), held = SyntheticImages(3, 2);
  const fs::path model = dir / "m.pt";
  const TrainReport report = TrainLearnedSegmenter(train, held, SmallOptions(), model);
  ASSERT_EQ(report.epoch_loss.size(), 4u);
  std::cerr << "losses " << report.epoch_loss.front() << " .. " << report.epoch_loss.back()
            << ", held-out pixel precision " << report.held_out.precision() << " recall "
            << report.held_out.recall() << "\n";
  // The loss of the last epoch is well below the first's (measured: about a third).
  EXPECT_LT(report.epoch_loss.back(), 0.7 * report.epoch_loss.front());
  EXPECT_EQ(report.device, "cpu");
  // The held-out ellipses' pixels are mostly found (measured ~0.9; bound with margin).
  EXPECT_GT(report.held_out.recall(), 0.6);
  EXPECT_GT(report.held_out.precision(), 0.3);

  auto segmenter = LoadLearnedSegmenter(model);
  EXPECT_THAT(segmenter->Describe(), HasSubstr("m.pt"));
  const PixelCounts again = EvaluatePixels(*segmenter, held);
  EXPECT_EQ(again.true_positive, report.held_out.true_positive);  // same weights after the trip
  EXPECT_EQ(again.false_positive, report.held_out.false_positive);
  const auto masks = segmenter->Segment(held[0].bgr, camera_t(0), frame_t(3));
  EXPECT_GE(masks.size(), 2u);
  for (const auto& m : masks) {
    EXPECT_EQ(m.source, InstanceMask::kCnn);
    EXPECT_GE(m.score, 0);
    EXPECT_LE(m.score, 1);
  }
  // Loading again gives the same masks.
  EXPECT_EQ(LoadLearnedSegmenter(model)->Segment(held[0].bgr, camera_t(0), frame_t(3)), masks);
  // Inference-time overrides of the stored thresholds and min area (--segnet-*): a higher
  // bird threshold keeps a subset of the pixels; 0 keeps the model's values; a huge min area
  // keeps nothing.
  auto pixels = [](const std::vector<InstanceMask>& found) {
    long long n = 0;
    for (const auto& m : found) n += m.area();
    return n;
  };
  LearnedSegmenterOptions tight;
  tight.threshold = 0.9;
  auto strict = LoadLearnedSegmenter(model, tight);
  EXPECT_THAT(strict->Describe(), HasSubstr("threshold 0.9"));
  const auto strict_masks = strict->Segment(held[0].bgr, camera_t(0), frame_t(3));
  EXPECT_LT(pixels(strict_masks), pixels(masks));
  const PixelCounts strict_counts = EvaluatePixels(*strict, held);
  EXPECT_LT(strict_counts.true_positive + strict_counts.false_positive,
            again.true_positive + again.false_positive);
  EXPECT_EQ(LoadLearnedSegmenter(model, LearnedSegmenterOptions{})
                ->Segment(held[0].bgr, camera_t(0), frame_t(3)),
            masks);
  LearnedSegmenterOptions huge;
  huge.min_area = 64 * 96 + 1;
  EXPECT_TRUE(LoadLearnedSegmenter(model, huge)->Segment(held[0].bgr, camera_t(0), frame_t(3)).empty());
  LearnedSegmenterOptions bad;
  bad.core_threshold = 1;
  EXPECT_THAT(ErrorOf([&] { LoadLearnedSegmenter(model, bad); }), HasSubstr("overrides"));

  const LearnedModelInfo info = ReadLearnedModelInfo(model);
  EXPECT_EQ(info.widths, (std::vector<int>{8, 16}));
  EXPECT_EQ(info.version, 3);
  EXPECT_EQ(info.head, LearnedModelInfo::Head::kCore);
  EXPECT_EQ(info.min_score, 0);  // SmallOptions stores no score threshold

  // Determinism: the same seed on one thread gives the same file, byte for byte; another
  // seed does not.
  const fs::path again_path = dir / "again.pt", other = dir / "other.pt";
  TrainOptions o = SmallOptions();
  o.epochs = 1;
  TrainLearnedSegmenter(train, {}, o, again_path);
  TrainLearnedSegmenter(train, {}, o, dir / "again2.pt");
  EXPECT_EQ(Bytes(again_path), Bytes(dir / "again2.pt"));
  o.seed = 2;
  TrainLearnedSegmenter(train, {}, o, other);
  EXPECT_NE(Bytes(again_path), Bytes(other));

  // Damaged files are InputErrors naming the file.
  const std::string bytes = Bytes(model);
  auto write = [&](const std::string& name, const std::string& text) {
    WriteFileAtomically(dir / name, text);
    return ErrorOf([&] { LoadLearnedSegmenter(dir / name); });
  };
  EXPECT_THAT(write("trunc.pt", bytes.substr(0, bytes.size() - 100)),
              HasSubstr("trunc.pt: "));
  EXPECT_THAT(write("trunc.pt", bytes.substr(0, bytes.size() - 100)), HasSubstr("truncated"));
  EXPECT_THAT(write("head.pt", bytes.substr(0, 30)), HasSubstr("no 'end' line: truncated"));
  std::string flipped = bytes;
  flipped[bytes.size() - 5] ^= 0x40;
  EXPECT_THAT(write("flip.pt", flipped), HasSubstr("flip.pt: the weights do not match"));
  std::string version = bytes;
  version.replace(0, std::string("aviary-segnet 1").size(), "aviary-segnet 7");
  EXPECT_THAT(write("v7.pt", version), HasSubstr("v7.pt: model format version 7"));
  EXPECT_THAT(write("empty.pt", ""), HasSubstr("empty.pt: not a valid learned segmenter model"));
  EXPECT_THAT(write("text.pt", "hello\nworld\n"), HasSubstr("does not start with 'aviary-segnet'"));
  std::string widths = bytes;
  widths.replace(widths.find("widths 8 16"), 11, "widths 8 17");
  EXPECT_THAT(write("arch.pt", widths), HasSubstr("arch.pt: tensor"));
  EXPECT_THAT(ErrorOf([&] { LoadLearnedSegmenter(dir / "missing.pt"); }),
              HasSubstr("missing.pt: cannot open"));

  // The stored score threshold (header min_score; the payload's hash does not cover the
  // header): applied when the run gives none, overridden by one it gives.
  const auto segment = [&](const fs::path& file, double min_score) {
    LearnedSegmenterOptions o;
    o.min_score = min_score;
    return LoadLearnedSegmenter(file, o)->Segment(held[0].bgr, camera_t(0), frame_t(3));
  };
  const auto with_score = [&](const std::string& value) {
    std::string text = bytes;
    text.replace(text.find("min_score 0\n"), 12, "min_score " + value + "\n");
    return text;
  };
  ASSERT_FALSE(masks.empty());
  float top = 0;
  for (const auto& m : masks) top = std::max(top, m.score);
  WriteFileAtomically(dir / "scored.pt", with_score(fmt::format("{}", top + 1e-3)));
  EXPECT_EQ(ReadLearnedModelInfo(dir / "scored.pt").min_score, top + 1e-3);
  EXPECT_TRUE(segment(dir / "scored.pt", 0).empty());     // every mask under the model's own
  EXPECT_EQ(segment(dir / "scored.pt", 1e-6), masks);     // the run's threshold wins
  EXPECT_THAT(write("badscore.pt", with_score("1.5")), HasSubstr("min_score 1.5 outside [0, 1)"));
  // Version 2 files (before head and peak_radius) load as core-head models, version 1 files
  // (before min_score) without a stored threshold; a file with a field its version does not
  // have is refused.
  std::string v2 = bytes;
  v2.replace(0, std::string("aviary-segnet 3").size(), "aviary-segnet 2");
  EXPECT_THAT(write("v2-field.pt", v2), HasSubstr("unknown field 'head'"));
  v2.erase(v2.find("head core\n"), 10);
  v2.erase(v2.find("peak_radius 3\n"), 14);
  WriteFileAtomically(dir / "v2.pt", v2);
  EXPECT_EQ(ReadLearnedModelInfo(dir / "v2.pt").version, 2);
  EXPECT_EQ(segment(dir / "v2.pt", 0), masks);
  std::string v1 = v2;
  v1.replace(0, std::string("aviary-segnet 2").size(), "aviary-segnet 1");
  EXPECT_THAT(write("v1-field.pt", v1), HasSubstr("unknown field 'min_score'"));
  v1.erase(v1.find("min_score 0\n"), 12);
  WriteFileAtomically(dir / "v1.pt", v1);
  EXPECT_EQ(ReadLearnedModelInfo(dir / "v1.pt").version, 1);
  EXPECT_EQ(segment(dir / "v1.pt", 0), masks);
}

// The centre head (--head centre): a heat map of the birds' centres and offsets to them
// instead of the core; it trains, its model file says so and loads back with the same
// weights, and its instances are about one per ellipse.
TEST(LearnedSegmenter, CentreHeadTrainsSavesLoadsAndFindsBirds) {
  testing::TempDir dir;
  const auto train = SyntheticImages(12, 1, 0, 2.0), held = SyntheticImages(3, 2, 0, 2.0);
  TrainOptions o = SmallOptions();
  o.model.head = LearnedModelInfo::Head::kCentre;
  o.model.peak_radius = 2;
  o.epochs = 6;
  const fs::path model = dir / "c.pt";
  const TrainReport report = TrainLearnedSegmenter(train, held, o, model);
  std::cerr << "losses " << report.epoch_loss.front() << " .. " << report.epoch_loss.back()
            << ", held-out pixel precision " << report.held_out.precision() << " recall "
            << report.held_out.recall() << "\n";
  EXPECT_LT(report.epoch_loss.back(), 0.7 * report.epoch_loss.front());
  EXPECT_GT(report.held_out.recall(), 0.6);
  EXPECT_GT(report.held_out.precision(), 0.3);
  const LearnedModelInfo info = ReadLearnedModelInfo(model);
  EXPECT_EQ(info.head, LearnedModelInfo::Head::kCentre);
  EXPECT_EQ(info.peak_radius, 2);
  auto segmenter = LoadLearnedSegmenter(model);
  EXPECT_THAT(segmenter->Describe(), HasSubstr("centre head"));
  const PixelCounts again = EvaluatePixels(*segmenter, held);
  EXPECT_EQ(again.true_positive, report.held_out.true_positive);
  const LearnedMaps maps = LearnedSegmenterMaps(*segmenter, held[0].bgr);
  ASSERT_FALSE(maps.offset_x.empty());
  ASSERT_EQ(maps.offset_y.size(), held[0].bgr.size());
  std::size_t found = 0;
  for (const auto& image : held)
    found += segmenter->Segment(image.bgr, camera_t(0), frame_t(0)).size();
  std::cerr << "centre head: " << found << " instances for 12 ellipses\n";
  EXPECT_GE(found, 8u);  // measured 11 (held-out pixels: precision 0.63, recall 0.96)
  EXPECT_LE(found, 16u);
  {
    // --segnet-flip: the maps averaged with the mirror image's are mirror-symmetric as a
    // function (the maps of the mirrored frame are the mirrored maps, offsets' x negated),
    // which the network alone is not.
    LearnedSegmenterOptions flip;
    flip.flip = true;
    auto flipped = LoadLearnedSegmenter(model, flip);
    EXPECT_THAT(flipped->Describe(), HasSubstr("mirror"));
    cv::Mat mirror;
    cv::flip(held[0].bgr, mirror, 1);
    const auto asymmetry = [&](InstanceSegmenter& s) {
      const LearnedMaps a = LearnedSegmenterMaps(s, held[0].bgr);
      LearnedMaps b = LearnedSegmenterMaps(s, mirror);
      for (cv::Mat* m : {&b.bird, &b.core, &b.offset_x, &b.offset_y}) cv::flip(*m, *m, 1);
      b.offset_x = -b.offset_x;
      double worst = 0;
      for (auto [x, y] : {std::pair{&a.bird, &b.bird}, {&a.core, &b.core},
                          {&a.offset_x, &b.offset_x}, {&a.offset_y, &b.offset_y}}) {
        worst = std::max(worst, cv::norm(*x, *y, cv::NORM_INF));
      }
      return worst;
    };
    EXPECT_LT(asymmetry(*flipped), 1e-4);
    EXPECT_GT(asymmetry(*segmenter), 1e-2);
  }
  {
    // --segnet-ensemble: a second training seed's model; the ensemble's maps are the mean of
    // the two models' maps, pixel by pixel, offsets included.
    TrainOptions o2 = o;
    o2.seed = 2;
    const fs::path second = dir / "c2.pt";
    TrainLearnedSegmenter(train, held, o2, second);
    LearnedSegmenterOptions both;
    both.ensemble = {second};
    auto ensemble = LoadLearnedSegmenter(model, both);
    EXPECT_THAT(ensemble->Describe(), HasSubstr("averaged with " + second.string()));
    auto other = LoadLearnedSegmenter(second);
    const LearnedMaps a = LearnedSegmenterMaps(*segmenter, held[0].bgr);
    const LearnedMaps b = LearnedSegmenterMaps(*other, held[0].bgr);
    const LearnedMaps mean = LearnedSegmenterMaps(*ensemble, held[0].bgr);
    double worst = 0, apart = 0;
    for (auto [x, y, m] : {std::tuple{&a.bird, &b.bird, &mean.bird}, {&a.core, &b.core, &mean.core},
                           {&a.offset_x, &b.offset_x, &mean.offset_x},
                           {&a.offset_y, &b.offset_y, &mean.offset_y}}) {
      cv::Mat expected = 0.5 * (*x + *y);
      worst = std::max(worst, cv::norm(expected, *m, cv::NORM_INF));
      apart = std::max(apart, cv::norm(*x, *y, cv::NORM_INF));
    }
    EXPECT_LT(worst, 1e-5);
    EXPECT_GT(apart, 1e-2);  // the seeds' models differ: the mean is not either one
    // A model with another head cannot be averaged with it.
    TrainOptions core = SmallOptions();
    core.epochs = 1;
    TrainLearnedSegmenter(train, {}, core, dir / "core.pt");
    LearnedSegmenterOptions mixed;
    mixed.ensemble = {dir / "core.pt"};
    EXPECT_THAT(ErrorOf([&] { LoadLearnedSegmenter(model, mixed); }),
                AllOf(HasSubstr("core.pt does not match"), HasSubstr("head")));
    mixed.ensemble = {dir / "missing.pt"};
    EXPECT_THAT(ErrorOf([&] { LoadLearnedSegmenter(model, mixed); }),
                HasSubstr("missing.pt: cannot open"));
  }
  // Options: a centre-head model needs the images' centre targets.
  EXPECT_THAT(ErrorOf([&] { TrainLearnedSegmenter(SyntheticImages(2, 3), {}, o, dir / "x.pt"); }),
              HasSubstr("has no centre targets"));
  o.model.peak_radius = 0;
  EXPECT_THAT(ErrorOf([&] { TrainLearnedSegmenter(train, {}, o, dir / "x.pt"); }),
              HasSubstr("--peak-radius 0"));
}

// The soft Dice term (--dice): training still converges and finds the ellipses, the masks are
// tighter than without it (Dice penalises every pixel put outside a bird; measured held-out
// pixel precision 0.60 plain, 0.71 with --dice 1, recall 0.98 and 0.94), and it is as
// deterministic as the plain loss.
TEST(LearnedSegmenter, DiceTermTrainsTighterMasks) {
  testing::TempDir dir;
  const auto train = SyntheticImages(12, 1), held = SyntheticImages(3, 2);
  const TrainReport plain = TrainLearnedSegmenter(train, held, SmallOptions(), dir / "plain.pt");
  TrainOptions o = SmallOptions();
  o.dice_weight = 1;
  const TrainReport dice = TrainLearnedSegmenter(train, held, o, dir / "dice.pt");
  std::cerr << "held-out pixel precision / recall: plain " << plain.held_out.precision() << " / "
            << plain.held_out.recall() << ", dice " << dice.held_out.precision() << " / "
            << dice.held_out.recall() << "\n";
  EXPECT_LT(dice.epoch_loss.back(), 0.7 * dice.epoch_loss.front());
  EXPECT_GT(dice.held_out.recall(), 0.6);
  EXPECT_GT(dice.held_out.precision(), plain.held_out.precision() + 0.03);
  TrainLearnedSegmenter(train, held, o, dir / "dice2.pt");
  EXPECT_EQ(Bytes(dir / "dice.pt"), Bytes(dir / "dice2.pt"));
  EXPECT_NE(Bytes(dir / "dice.pt"), Bytes(dir / "plain.pt"));
}

// Hard-negative mining (--hard-negatives): with bird-coloured bars across the frames, the
// plain class-balanced BCE lets the bars' pixels through (they are a sliver of the negatives'
// mean), the mined loss learns them as background: held-out pixel precision goes up, recall
// stays, and training stays deterministic.
TEST(LearnedSegmenter, HardNegativesLearnBirdColouredBarsAsBackground) {
  testing::TempDir dir;
  const auto train = SyntheticImages(12, 1, 3), held = SyntheticImages(3, 2, 3);
  TrainOptions o = SmallOptions();
  o.epochs = 6;
  const TrainReport plain = TrainLearnedSegmenter(train, held, o, dir / "plain.pt");
  o.hard_negative_ratio = 3;
  const TrainReport hard = TrainLearnedSegmenter(train, held, o, dir / "hard.pt");
  std::cerr << "held-out pixel precision / recall: plain " << plain.held_out.precision() << " / "
            << plain.held_out.recall() << ", hard negatives " << hard.held_out.precision()
            << " / " << hard.held_out.recall() << "\n";
  EXPECT_GT(hard.held_out.precision(), plain.held_out.precision() + 0.05);
  EXPECT_GT(hard.held_out.recall(), 0.6);
  TrainLearnedSegmenter(train, held, o, dir / "hard2.pt");
  EXPECT_EQ(Bytes(dir / "hard.pt"), Bytes(dir / "hard2.pt"));
}

// Colour jitter (--colour-jitter): held-out frames under other light (brighter and bluer
// than every training frame) are segmented better by a model trained with jittered colours,
// and training stays deterministic.
TEST(LearnedSegmenter, ColourJitterCarriesTheModelToOtherLight) {
  testing::TempDir dir;
  const auto train = SyntheticImages(12, 1);
  auto held = SyntheticImages(3, 2);
  for (TrainingImage& image : held) {
    cv::multiply(image.bgr, cv::Scalar(1.35, 1.2, 1.1), image.bgr);
    cv::add(image.bgr, cv::Scalar::all(20), image.bgr);
  }
  TrainOptions o = SmallOptions();
  o.epochs = 6;
  const TrainReport plain = TrainLearnedSegmenter(train, held, o, dir / "plain.pt");
  o.colour_jitter = 0.3;
  const TrainReport jitter = TrainLearnedSegmenter(train, held, o, dir / "jitter.pt");
  auto f1 = [](const PixelCounts& c) {
    return 2 * c.precision() * c.recall() / std::max(1e-9, c.precision() + c.recall());
  };
  std::cerr << "held-out pixel precision / recall under other light: plain "
            << plain.held_out.precision() << " / " << plain.held_out.recall() << ", jitter "
            << jitter.held_out.precision() << " / " << jitter.held_out.recall() << "\n";
  EXPECT_GT(f1(jitter.held_out), f1(plain.held_out) + 0.05);  // measured: 0.60 -> 0.79
  TrainLearnedSegmenter(train, held, o, dir / "jitter2.pt");
  EXPECT_EQ(Bytes(dir / "jitter.pt"), Bytes(dir / "jitter2.pt"));
}

// A training option that changes what the network is trained on: the model differs from the
// plain recipe's, the network still learns the birds (as the plain test), and training stays
// deterministic with it.
void ExpectAnotherModelDeterministically(const std::function<void(TrainOptions*)>& set,
                                         const std::string& name) {
  testing::TempDir dir;
  const auto train = SyntheticImages(12, 1), held = SyntheticImages(3, 2);
  TrainOptions o = SmallOptions();
  const TrainReport plain = TrainLearnedSegmenter(train, held, o, dir / "plain.pt");
  set(&o);
  const TrainReport other = TrainLearnedSegmenter(train, held, o, dir / "other.pt");
  std::cerr << "held-out pixel recall: plain " << plain.held_out.recall() << ", " << name << " "
            << other.held_out.recall() << "\n";
  EXPECT_GT(other.held_out.recall(), 0.6) << name;
  EXPECT_NE(Bytes(dir / "plain.pt"), Bytes(dir / "other.pt")) << name;
  TrainLearnedSegmenter(train, held, o, dir / "other2.pt");
  EXPECT_EQ(Bytes(dir / "other.pt"), Bytes(dir / "other2.pt")) << name;
}

// Scale jitter (the crops' resizing itself is CutTrainingCrop's test). On synthetic ellipses,
// found by their colour, it does not change the held-out pixel figures much either way
// (measured with held-out ellipses 0.5, 2 and 3 times the training's size).
TEST(LearnedSegmenter, ScaleJitterTrainsAnotherModelDeterministically) {
  ExpectAnotherModelDeterministically([](TrainOptions* o) { o->scale_jitter = 0.5; }, "jitter");
}

// Crops by bird (the draw itself is BirdCropSampler's test).
TEST(LearnedSegmenter, BirdCropPowerTrainsAnotherModelDeterministically) {
  ExpectAnotherModelDeterministically([](TrainOptions* o) { o->bird_crop_power = 0; }, "by bird");
}

TEST(LearnedSegmenter, OptionsAreChecked) {
  TrainOptions o = SmallOptions();
  o.bird_crop_power = 3;
  EXPECT_THAT(ErrorOf([&] { o.Check(); }), HasSubstr("--bird-crop-power 3"));
  o = SmallOptions();
  o.colour_jitter = 0.7;
  EXPECT_THAT(ErrorOf([&] { o.Check(); }), HasSubstr("--colour-jitter 0.7"));
  o = SmallOptions();
  o.scale_jitter = 1.5;
  EXPECT_THAT(ErrorOf([&] { o.Check(); }), HasSubstr("--scale-jitter 1.5"));
  o = SmallOptions();
  o.dice_weight = -1;
  EXPECT_THAT(ErrorOf([&] { o.Check(); }), HasSubstr("--dice -1"));
  o = SmallOptions();
  o.hard_negative_ratio = -2;
  EXPECT_THAT(ErrorOf([&] { o.Check(); }), HasSubstr("--hard-negatives -2"));
  o = SmallOptions();
  o.crop = 33;
  EXPECT_THAT(ErrorOf([&] { o.Check(); }), HasSubstr("--crop 33"));
  o = SmallOptions();
  o.device = "tpu";
  EXPECT_THAT(ErrorOf([&] { o.Check(); }), HasSubstr("--device tpu"));
  o = SmallOptions();
  o.device = "cuda";  // Debian's libtorch has no CUDA: a clear error, not a crash
  const auto images = SyntheticImages(2, 1);
  testing::TempDir dir;
  const std::string error = ErrorOf([&] { TrainLearnedSegmenter(images, {}, o, dir / "m.pt"); });
  if (error != "(no error)") {
    EXPECT_THAT(error, HasSubstr("--device cuda"));
  }
}

#if defined(__GLIBC__)
// After KeepFreedMemory a block far above glibc's mmap threshold comes from the heap, not a
// fresh mapping (mallinfo2's hblks counts the mapped blocks), and freed it stays there.
TEST(KeepFreedMemory, LargeBlocksComeFromTheHeap) {
  KeepFreedMemory();
  const std::size_t mapped_before = mallinfo2().hblks;
  constexpr std::size_t kBytes = 64 << 20;  // twice the largest mmap threshold
  for (int round = 0; round < 2; ++round) {
    auto* block = static_cast<unsigned char*>(std::malloc(kBytes));
    ASSERT_NE(block, nullptr);
    block[0] = block[kBytes - 1] = 1;
    EXPECT_EQ(mallinfo2().hblks, mapped_before) << "round " << round;
    std::free(block);
  }
  EXPECT_GE(mallinfo2().arena, kBytes);  // the heap kept the memory
}

// The same in a thread of its own, as the pipeline runs the network: blocks that together
// overflow a thread arena's first heap (64 MB) stay in the process when freed. Without
// M_ARENA_MAX 1 the thread gets an arena of its own, which deletes (unmaps) an extra heap
// whenever it empties, so every round mapped 40 MB afresh (mallinfo2's arena: the bytes the
// arenas hold from the system, summed over them).
TEST(KeepFreedMemory, AThreadsLargeBlocksStayInTheProcess) {
  KeepFreedMemory();
  constexpr std::size_t kBytes = 40 << 20;  // two of them do not fit one 64 MB heap
  std::vector<std::pair<std::size_t, std::size_t>> held;  // (while in use, after the free)
  std::thread worker([&] {
    for (int round = 0; round < 2; ++round) {
      auto* a = static_cast<unsigned char*>(std::malloc(kBytes));
      auto* b = static_cast<unsigned char*>(std::malloc(kBytes));
      if (a == nullptr || b == nullptr) return;
      a[0] = a[kBytes - 1] = b[0] = b[kBytes - 1] = 1;
      const std::size_t in_use = mallinfo2().arena;
      std::free(b);
      std::free(a);
      held.emplace_back(in_use, mallinfo2().arena);
    }
  });
  worker.join();
  ASSERT_EQ(held.size(), 2u);
  for (const auto& [in_use, after] : held) {
    EXPECT_GE(in_use, 2 * kBytes);
    EXPECT_GE(after, in_use);  // nothing given back
  }
}
#endif

}  // namespace
}  // namespace aviary
