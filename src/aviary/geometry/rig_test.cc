#include "aviary/geometry/rig.h"

#include <gtest/gtest.h>

#include "aviary/geometry/synthetic_rig.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

TEST(Rig, DuplicateNamesAreRejected) {
  Intrinsics in;
  in.width = 10;
  in.height = 10;
  in.fx = in.fy = 10;
  EXPECT_THROW(Rig({Camera("a", in, {}), Camera("a", in, {})}), InputError);
  const Rig rig({Camera("a", in, {}), Camera("b", in, {})});
  EXPECT_EQ(rig.Find("b"), camera_t{1});
  EXPECT_FALSE(rig.Find("c").has_value());
}

TEST(Rig, EveryPointOfTheAviaryIsSeenByAtLeastTwoReferenceCameras) {
  const Rig rig = MakeBoxRig();
  ASSERT_EQ(rig.size(), 8u);
  int points = 0, covered = 0;
  for (double x = 0.3; x < 5.8; x += 0.5) {
    for (double y = 0.3; y < 2.2; y += 0.4) {
      for (double z = 0.3; z < 2.2; z += 0.4) {
        ++points;
        if (rig.CamerasSeeing({x, y, z}).size() >= 2) ++covered;
      }
    }
  }
  // The paper's rig: "all points in the aviary volume can be observed by at least two cameras".
  EXPECT_EQ(covered, points);
  // A point outside every frustum: far above the aviary.
  EXPECT_TRUE(rig.CamerasSeeing({3.0, 1.2, 50.0}).empty());
}

}  // namespace
}  // namespace aviary
