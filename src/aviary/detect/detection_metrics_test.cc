#include "aviary/detect/detection_metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "aviary/util/error.h"

namespace aviary {
namespace {

// A dense mask of the pixels of `region` that are non-zero.
InstanceMask MaskOf(const cv::Mat& region, int view = 0) {
  InstanceMask mask;
  mask.camera = camera_t(view);
  for (int r = 0; r < region.rows; ++r) {
    for (int c = 0; c < region.cols;) {
      if (!region.at<std::uint8_t>(r, c)) {
        ++c;
        continue;
      }
      int end = c;
      while (end < region.cols && region.at<std::uint8_t>(r, end)) ++end;
      mask.runs.push_back({r, c, end});
      c = end;
    }
  }
  return mask;
}

InstanceMask RectMask(cv::Rect rect, cv::Size size) {
  cv::Mat region = cv::Mat::zeros(size, CV_8UC1);
  region(rect).setTo(1);
  return MaskOf(region);
}

TEST(DetectionMetrics, HandMadeFrameGivesHandComputedFigures) {
  const cv::Size size(40, 30);
  cv::Mat ids = cv::Mat::zeros(size, CV_8UC1);
  ids(cv::Rect(0, 0, 10, 10)).setTo(1);    // bird 0, perched, 100 px
  ids(cv::Rect(20, 0, 10, 10)).setTo(2);   // bird 1, flying, 100 px
  ids(cv::Rect(0, 20, 10, 10)).setTo(3);   // bird 2, perched, 100 px, missed
  ids(cv::Rect(30, 20, 4, 4)).setTo(4);    // bird 3, flying, 16 px: below min_pixels
  auto state = [](int bird) { return bird % 2 == 0 ? BirdState::kPerched : BirdState::kFlying; };
  const std::vector<InstanceMask> masks = {
      RectMask({0, 0, 10, 8}, size),    // bird 0: IoU 80 / 100 = 0.8, matched
      RectMask({0, 0, 10, 2}, size),    // bird 0 again: IoU 0.2, a false positive (perched)
      RectMask({25, 0, 10, 10}, size),  // bird 1: IoU 50 / 150 = 0.33, false (flying)
      RectMask({12, 12, 5, 5}, size),   // background: false, overall only
      RectMask({30, 20, 4, 4}, size),   // the too-small bird: ignored
  };
  DetectionEvaluator evaluator({}, 2);
  evaluator.Add(1, ids, masks, state);
  const auto& r = evaluator.result();
  EXPECT_EQ(r.overall.truths, 3);
  EXPECT_EQ(r.overall.found, 1);
  EXPECT_EQ(r.overall.masks, 4);
  EXPECT_EQ(r.overall.matched, 1);
  EXPECT_EQ(r.ignored_masks, 1);
  EXPECT_DOUBLE_EQ(r.overall.precision(), 0.25);
  EXPECT_DOUBLE_EQ(r.overall.recall(), 1.0 / 3);
  EXPECT_EQ(r.perched.truths, 2);
  EXPECT_EQ(r.perched.masks, 2);
  EXPECT_DOUBLE_EQ(r.perched.precision(), 0.5);
  EXPECT_DOUBLE_EQ(r.perched.recall(), 0.5);
  EXPECT_EQ(r.flying.truths, 1);
  EXPECT_DOUBLE_EQ(r.flying.precision(), 0);
  EXPECT_DOUBLE_EQ(r.flying.recall(), 0);
  EXPECT_EQ(r.per_view[0].truths, 0);
  EXPECT_EQ(r.per_view[1].masks, 4);
  EXPECT_EQ(r.overall.misses.total(), r.overall.truths - r.overall.found);
  EXPECT_EQ(r.perched.misses.unseen, 1);  // bird 2
  EXPECT_EQ(r.flying.misses.oversized, 1);  // bird 1: half of it under a mask twice its size

  // A looser threshold matches bird 1's mask too.
  DetectionEvaluator loose({.iou = 0.3}, 2);
  loose.Add(0, ids, masks, state);
  EXPECT_DOUBLE_EQ(loose.result().flying.recall(), 1);
  EXPECT_DOUBLE_EQ(loose.result().overall.precision(), 0.5);
}

TEST(DetectionMetrics, EveryMissedBirdIsGivenOneReason) {
  const cv::Size size(100, 40);
  cv::Mat ids = cv::Mat::zeros(size, CV_8UC1);
  ids(cv::Rect(0, 0, 10, 10)).setTo(1);    // bird 0: no mask
  ids(cv::Rect(20, 0, 10, 10)).setTo(2);   // birds 1 and 2: neighbours in one mask
  ids(cv::Rect(30, 0, 10, 10)).setTo(3);
  ids(cv::Rect(50, 0, 10, 10)).setTo(4);   // bird 3: two pieces
  ids(cv::Rect(70, 0, 10, 10)).setTo(5);   // bird 4: a mask with a shadow hanging off it
  ids(cv::Rect(0, 20, 10, 10)).setTo(6);   // birds 5 and 6: one mask, IoU 0.5 with each
  ids(cv::Rect(10, 20, 10, 10)).setTo(7);
  auto state = [](int bird) { return bird % 2 == 0 ? BirdState::kPerched : BirdState::kFlying; };
  const std::vector<InstanceMask> masks = {
      RectMask({0, 0, 10, 1}, size),     // 10 of bird 0's 100 pixels would see it: 9 do not
      RectMask({20, 0, 20, 12}, size),   // IoU 100 / 240 with birds 1 and 2
      RectMask({50, 0, 3, 10}, size),    // 30 px of bird 3
      RectMask({53, 0, 4, 10}, size),    // 40 px of bird 3: IoU 0.4, under half of it
      RectMask({68, 0, 12, 20}, size),   // all of bird 4 and 140 px of background: IoU 0.417
      RectMask({0, 20, 20, 10}, size),   // birds 5 and 6: matched to 5 (the tie's lower id)
  };
  auto unseen_mask = masks;
  unseen_mask[0] = RectMask({0, 0, 9, 1}, size);
  DetectionEvaluator evaluator({}, 1);
  evaluator.Add(0, ids, unseen_mask, state);
  const auto& r = evaluator.result();
  EXPECT_EQ(r.overall.truths, 7);
  EXPECT_EQ(r.overall.found, 1);
  const MissCounts& all = r.overall.misses;
  EXPECT_EQ(all.unseen, 1);
  EXPECT_EQ(all.merged, 2);
  EXPECT_EQ(all.fragment, 1);
  EXPECT_EQ(all.oversized, 1);
  EXPECT_EQ(all.taken, 1);
  EXPECT_EQ(all.total(), r.overall.truths - r.overall.found);
  // By state: perched birds 0, 2, 4, 6; flying 1, 3, 5 (found).
  EXPECT_EQ(r.perched.misses.unseen, 1);
  EXPECT_EQ(r.perched.misses.merged, 1);
  EXPECT_EQ(r.perched.misses.oversized, 1);
  EXPECT_EQ(r.perched.misses.taken, 1);
  EXPECT_EQ(r.flying.misses.merged, 1);
  EXPECT_EQ(r.flying.misses.fragment, 1);
  EXPECT_EQ(r.flying.misses.total(), 2);
  EXPECT_EQ(r.per_view[0].misses.total(), 6);

  // A tenth of the bird covered is a fragment, not unseen.
  DetectionEvaluator tenth({}, 1);
  tenth.Add(0, ids, masks, state);
  EXPECT_EQ(tenth.result().overall.misses.unseen, 0);
  EXPECT_EQ(tenth.result().overall.misses.fragment, 2);
}

TEST(DetectionMetrics, SubsampledMaskCountsItsBlocks) {
  cv::Mat ids = cv::Mat::zeros(20, 20, CV_8UC1);
  ids(cv::Rect(0, 0, 8, 8)).setTo(1);
  InstanceMask mask;  // a step-4 grid over the 8 x 8 square: 4 pixels standing for 64
  mask.step = 4;
  mask.runs = {{0, 0, 1}, {0, 4, 5}, {4, 0, 1}, {4, 4, 5}};
  const MaskOverlap overlap = OverlapWithInstances(mask, ids);
  EXPECT_EQ(overlap.area, 64);
  ASSERT_EQ(overlap.by_id.size(), 1u);
  EXPECT_EQ(overlap.by_id[0], std::make_pair(1, 64L));
  // Blocks are clipped at the image border.
  mask.runs = {{16, 16, 17}};
  mask.step = 8;
  EXPECT_EQ(OverlapWithInstances(mask, ids).area, 16);
}

TEST(DetectionMetrics, SplitByTheBirdsVisibleSize) {
  EXPECT_EQ(SizeBin(20), 0);
  EXPECT_EQ(SizeBin(49), 0);
  EXPECT_EQ(SizeBin(50), 1);
  EXPECT_EQ(SizeBin(399), 3);
  EXPECT_EQ(SizeBin(400), 4);
  EXPECT_EQ(SizeBin(1599), 5);
  EXPECT_EQ(SizeBin(1600), 6);
  const cv::Size size(120, 60);
  cv::Mat ids = cv::Mat::zeros(size, CV_8UC1);
  ids(cv::Rect(0, 0, 6, 5)).setTo(1);     // bird 0, perched, 30 px: bin 0, found
  ids(cv::Rect(10, 0, 10, 15)).setTo(2);  // bird 1, flying, 150 px: bin 2, missed (unseen)
  ids(cv::Rect(30, 0, 40, 40)).setTo(3);  // bird 2, perched, 1600 px: bin 6, found
  ids(cv::Rect(80, 0, 10, 15)).setTo(4);  // bird 3, perched, 150 px: bin 2, a fragment
  auto state = [](int bird) { return bird == 1 ? BirdState::kFlying : BirdState::kPerched; };
  const std::vector<InstanceMask> masks = {
      RectMask({0, 0, 6, 5}, size),      // bird 0 exactly
      RectMask({30, 0, 40, 36}, size),   // bird 2: IoU 0.9
      RectMask({80, 0, 10, 5}, size),    // a third of bird 3
      RectMask({100, 40, 10, 10}, size), // background: in no bin
  };
  DetectionEvaluator evaluator({}, 2);
  evaluator.Add(0, ids, masks, state);
  const auto& bins = evaluator.result().by_size;
  EXPECT_EQ(bins[0].perched.truths, 1);
  EXPECT_EQ(bins[0].perched.found, 1);
  EXPECT_EQ(bins[0].perched.masks, 1);
  EXPECT_EQ(bins[2].flying.truths, 1);
  EXPECT_EQ(bins[2].flying.misses.unseen, 1);
  EXPECT_EQ(bins[2].perched.truths, 1);
  EXPECT_EQ(bins[2].perched.found, 0);
  EXPECT_EQ(bins[2].perched.masks, 1);  // the fragment counts for the bird it lies on
  EXPECT_EQ(bins[2].perched.misses.fragment, 1);
  EXPECT_EQ(bins[6].perched.truths, 1);
  EXPECT_EQ(bins[6].perched.found, 1);
  long truths = 0, masks_counted = 0;
  for (const auto& bin : bins) {
    truths += bin.perched.truths + bin.flying.truths;
    masks_counted += bin.perched.masks + bin.flying.masks;
  }
  EXPECT_EQ(truths, evaluator.result().overall.truths);
  EXPECT_EQ(masks_counted, 3);  // all but the background's

  // The same frame again in view 1, bird 2 now missed: per (view, bird), in that order.
  evaluator.Add(1, ids, {masks[0]}, state);
  const auto& bird_views = evaluator.result().per_bird_view;
  ASSERT_EQ(bird_views.size(), 8u);
  EXPECT_EQ(bird_views[2].view, 0);
  EXPECT_EQ(bird_views[2].bird, 2);
  EXPECT_EQ(bird_views[2].found, 1);
  EXPECT_EQ(bird_views[2].visible_pixels, 1600);
  const BirdViewCounts& flying = bird_views[5];
  EXPECT_EQ(flying.view, 1);
  EXPECT_EQ(flying.bird, 1);
  EXPECT_EQ(flying.truths, 1);
  EXPECT_EQ(flying.perched, 0);
  EXPECT_EQ(flying.misses.unseen, 1);
  EXPECT_EQ(bird_views[6].found, 0);
  EXPECT_EQ(bird_views[6].misses.total(), 1);
  EXPECT_EQ(bird_views[7].bird, 3);
  EXPECT_EQ(bird_views[7].perched, 1);
  EXPECT_EQ(bird_views[7].misses.unseen, 1);
}

TEST(DetectionMetrics, BadOptionsNameTheFlag) {
  EXPECT_THROW(DetectionEvalOptions{.iou = 0}.Check(), InputError);
  try {
    DetectionEvalOptions{.iou = 0.5, .min_pixels = 0}.Check();
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("--min-pixels"));
  }
}

}  // namespace
}  // namespace aviary
