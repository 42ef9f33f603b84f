#include "aviary/calib/rig_summary.h"

#include <gtest/gtest.h>

#include "aviary/geometry/synthetic_rig.h"

namespace aviary {
namespace {

TEST(RigSummary, ReferenceRigHasItsFieldOfViewAndOverlaps) {
  const Rig rig = MakeBoxRig();
  const RigSummary summary = SummarizeRig(rig);
  ASSERT_EQ(summary.cameras.size(), 8u);
  EXPECT_EQ(summary.pairs.size(), 28u);
  for (const auto& c : summary.cameras) {
    EXPECT_NEAR(c.horizontal_fov_deg, 48.0, 0.05);
    // 1200/1920 of the width's tangent: 2 atan(0.625 tan 24 deg) = 31.1 degrees.
    EXPECT_NEAR(c.vertical_fov_deg, 31.1, 0.1);
    EXPECT_NEAR(c.view_direction.norm(), 1.0, 1e-12);
  }
  EXPECT_NEAR(summary.cameras[0].centre.x(), 0.05, 1e-12);
  // cam0 and cam2 are at opposite top corners looking at each other's half: they overlap.
  const auto& p02 = summary.pairs[1];
  ASSERT_EQ(p02.b, camera_t{2});
  EXPECT_TRUE(p02.overlap());
  EXPECT_NEAR(p02.baseline_m, std::hypot(5.9, 2.3), 1e-9);
  EXPECT_NE(FormatRigSummary(summary).find("cam0"), std::string::npos);
}

TEST(RigSummary, CamerasLookingAwayFromEachOtherDoNotOverlap) {
  Intrinsics in;
  in.width = 640;
  in.height = 480;
  in.fx = in.fy = 500;
  in.cx = 319.5;
  in.cy = 239.5;
  const Rig rig({Camera("east", in, CamFromWorldLookingAt({0, 0, 1}, {5, 0, 1})),
                 Camera("west", in, CamFromWorldLookingAt({-0.5, 0, 1}, {-5, 0, 1}))});
  const RigSummary summary = SummarizeRig(rig);
  ASSERT_EQ(summary.pairs.size(), 1u);
  EXPECT_FALSE(summary.pairs[0].overlap());
  EXPECT_DOUBLE_EQ(summary.pairs[0].a_seen_by_b, 0.0);
}

}  // namespace
}  // namespace aviary
