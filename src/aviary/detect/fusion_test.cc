#include "aviary/detect/fusion.h"

#include <gtest/gtest.h>

#include "aviary/util/testing.h"

namespace aviary {
namespace {

// A dense mask covering columns [x0, x1) of rows [y0, y1).
InstanceMask Rect(int x0, int y0, int x1, int y1, InstanceMask::Source source) {
  InstanceMask mask;
  mask.source = source;
  mask.score = source == InstanceMask::kCnn ? 0.9f : 1.0f;
  for (int r = y0; r < y1; ++r) mask.runs.push_back({r, x0, x1});
  return mask;
}

// A step-s subsampled mask keeping the grid pixels (multiples of s) of [x0, x1) x [y0, y1).
InstanceMask Grid(int x0, int y0, int x1, int y1, int s) {
  InstanceMask mask;
  mask.step = s;
  for (int r = y0; r < y1; r += s) {
    for (int c = x0; c < x1; c += s) mask.runs.push_back({r, c, c + 1});
  }
  return mask;
}

constexpr auto kCnn = InstanceMask::kCnn;
constexpr auto kMotion = InstanceMask::kMotion;

TEST(Fusion, OverlapExactlyHalfIsOneInstance) {
  const InstanceMask cnn = Rect(0, 0, 10, 10, kCnn);  // 100 pixels
  // Shifted 5 columns: 50 shared pixels over the smaller's 100 = 0.5 exactly.
  EXPECT_DOUBLE_EQ(OverlapOverSmaller(cnn, Rect(5, 0, 15, 10, kMotion)), 0.5);
  EXPECT_DOUBLE_EQ(OverlapOverSmaller(cnn, Rect(6, 0, 16, 10, kMotion)), 0.4);
  FusionResult fused = FuseMasks({cnn}, {Rect(5, 0, 15, 10, kMotion)}, 2000);
  ASSERT_EQ(fused.masks.size(), 1u);
  EXPECT_EQ(fused.masks[0].source, kCnn);
  EXPECT_EQ(fused.duplicates, 1);
  // Just under half: two instances, the CNN's first.
  fused = FuseMasks({cnn}, {Rect(6, 0, 16, 10, kMotion)}, 2000);
  ASSERT_EQ(fused.masks.size(), 2u);
  EXPECT_EQ(fused.masks[0].source, kCnn);
  EXPECT_EQ(fused.masks[1].source, kMotion);
  EXPECT_EQ(fused.duplicates, 0);
}

TEST(Fusion, ContainedMasksEitherWayKeepTheCnnMask) {
  const InstanceMask big_cnn = Rect(0, 0, 40, 40, kCnn);
  const InstanceMask small_motion = Rect(10, 10, 14, 14, kMotion);
  EXPECT_DOUBLE_EQ(OverlapOverSmaller(big_cnn, small_motion), 1.0);
  FusionResult fused = FuseMasks({big_cnn}, {small_motion}, 2000);
  ASSERT_EQ(fused.masks.size(), 1u);
  EXPECT_EQ(fused.masks[0], big_cnn);
  // A motion blob holding two perched birds the CNN separates: both CNN masks stay.
  const InstanceMask blob = Rect(0, 0, 30, 10, kMotion);
  fused = FuseMasks({Rect(0, 0, 10, 10, kCnn), Rect(20, 0, 30, 10, kCnn)}, {blob}, 2000);
  ASSERT_EQ(fused.masks.size(), 2u);
  EXPECT_EQ(fused.masks[0].source, kCnn);
  EXPECT_EQ(fused.masks[1].source, kCnn);
  EXPECT_EQ(fused.duplicates, 1);
}

TEST(Fusion, SubsampledMasksCountTheirBlocks) {
  // Step 2, kept pixels (0,0) (0,2) (2,0) (2,2): the 4x4 block [0,4) x [0,4), area 16.
  const InstanceMask grid = Grid(0, 0, 4, 4, 2);
  ASSERT_EQ(grid.area(), 4);
  // A dense 4x4 square two columns to the right shares 2 x 4 = 8 of 16 pixels: 0.5.
  EXPECT_DOUBLE_EQ(OverlapOverSmaller(grid, Rect(2, 0, 6, 4, kCnn)), 0.5);
  // Three columns to the right: 4 of 16. (Counting kept pixels alone would give 2 of 4 = 0.5
  // with the square at column 2 and 0 here.)
  EXPECT_DOUBLE_EQ(OverlapOverSmaller(grid, Rect(3, 0, 7, 4, kCnn)), 0.25);
  // A smaller dense mask inside one block: over the smaller area, 1.
  EXPECT_DOUBLE_EQ(OverlapOverSmaller(grid, Rect(1, 1, 2, 2, kCnn)), 1.0);
  // Two subsampled masks: steps 2 and 3 over the same 12 x 12 square share all of it.
  EXPECT_DOUBLE_EQ(OverlapOverSmaller(Grid(0, 0, 12, 12, 2), Grid(0, 0, 12, 12, 3)), 1.0);
  // Step 3 over [0,12)^2 (144) against step 2 over [6,18)^2 (144): [6,12)^2 = 36 shared.
  EXPECT_DOUBLE_EQ(OverlapOverSmaller(Grid(0, 0, 12, 12, 3), Grid(6, 6, 18, 18, 2)), 0.25);

  FusionResult fused = FuseMasks({Rect(2, 0, 6, 4, kCnn)}, {grid}, 2000);
  EXPECT_EQ(fused.masks.size(), 1u);
  fused = FuseMasks({Rect(3, 0, 7, 4, kCnn)}, {grid}, 2000);
  EXPECT_EQ(fused.masks.size(), 2u);
}

TEST(Fusion, DisjointAndEmptyMasks) {
  EXPECT_EQ(OverlapOverSmaller(Rect(0, 0, 5, 5, kCnn), Rect(5, 0, 10, 5, kMotion)), 0.0);
  EXPECT_EQ(OverlapOverSmaller(Rect(0, 0, 5, 5, kCnn), Rect(0, 5, 5, 10, kMotion)), 0.0);
  EXPECT_EQ(OverlapOverSmaller(Rect(0, 0, 5, 5, kCnn), InstanceMask{}), 0.0);
  const FusionResult fused = FuseMasks({}, {Rect(0, 0, 5, 5, kMotion)}, 2000);
  ASSERT_EQ(fused.masks.size(), 1u);
  EXPECT_EQ(fused.masks[0].source, kMotion);
}

TEST(Fusion, CapsEveryMaskAfterFusion) {
  // The 60x60 motion blob contains the CNN's 40x40 square: a duplicate. Every mask left,
  // the CNN's too, is then capped at 1000 pixels (step 2).
  FusionResult fused = FuseMasks({Rect(0, 0, 40, 40, kCnn)},
                                 {Rect(0, 0, 60, 60, kMotion), Rect(100, 0, 160, 50, kMotion)},
                                 1000);
  ASSERT_EQ(fused.masks.size(), 2u);
  EXPECT_EQ(fused.duplicates, 1);
  for (const auto& mask : fused.masks) {
    EXPECT_LE(mask.area(), 1000);
    EXPECT_GT(mask.step, 1);
  }
  EXPECT_EQ(fused.masks[0].source, kCnn);
  EXPECT_EQ(fused.masks[1].bbox().x, 100);
}

}  // namespace
}  // namespace aviary

namespace aviary {
namespace {

TEST(Fusion, PreferMotionKeepsTheMotionMaskOfABirdBothFound) {
  // A bloated CNN mask around a flying bird's tight motion mask, and a perched bird that only
  // the CNN finds.
  const InstanceMask bloated = Rect(0, 0, 20, 20, InstanceMask::kCnn);
  const InstanceMask tight = Rect(5, 5, 12, 12, InstanceMask::kMotion);
  const InstanceMask perched = Rect(40, 40, 46, 44, InstanceMask::kCnn);
  const FusionResult fused =
      FuseMasks({bloated, perched}, {tight}, 2000, 0.5, FusionPrefer::kMotion);
  ASSERT_EQ(fused.masks.size(), 2u);
  EXPECT_EQ(fused.masks[0], tight);
  EXPECT_EQ(fused.masks[1], perched);
  EXPECT_EQ(fused.duplicates, 1);
  const FusionResult design = FuseMasks({bloated, perched}, {tight}, 2000, 0.5, FusionPrefer::kCnn);
  ASSERT_EQ(design.masks.size(), 2u);
  EXPECT_EQ(design.masks[0], bloated);
  EXPECT_EQ(ParseFusionPrefer("cnn"), FusionPrefer::kCnn);
  EXPECT_NE(testing::ErrorOf([] { ParseFusionPrefer("both"); }).find("--fusion-prefer both"),
            std::string::npos);
}

}  // namespace
}  // namespace aviary
