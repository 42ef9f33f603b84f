#include "aviary/geometry/occluders.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(Occluders, FirstHitAgreesWithMarchingAlongTheRay) {
  Occluders o;
  o.capsules.push_back({{1, 1, 0}, {1, 1, 2.4}, 0.03});       // a pole
  o.capsules.push_back({{2, 0.8, 2}, {2.7, 0.8, 2}, 0.012});  // a perch
  o.boxes.push_back({{3, 1, 0}, {3.4, 1.3, 0.05}});           // a tray
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int hits = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3d origin(0.2 + 0.3 * u(rng), 0.3 + 0.2 * u(rng), 1.2 + u(rng));
    // Aim near an occluder (and so miss it narrowly or graze it as often as hit it).
    const Eigen::Vector3d target =
        k % 3 == 0 ? Eigen::Vector3d(1 + 0.06 * u(rng), 1 + 0.06 * u(rng), 1.2 + u(rng))
        : k % 3 == 1
            ? Eigen::Vector3d(2.35 + 0.4 * u(rng), 0.8 + 0.03 * u(rng), 2 + 0.03 * u(rng))
            : Eigen::Vector3d(3.2 + 0.3 * u(rng), 1.15 + 0.2 * u(rng), 0.03 + 0.04 * u(rng));
    const Eigen::Vector3d d = (target - origin).normalized();
    const double margin = k % 2 == 0 ? 0.0 : 0.02;
    const double t = FirstOccluderHit(o, origin, d, margin);
    // March in 0.2 mm steps: the first step inside (NearOccluder) must be within a step of t.
    double marched = std::numeric_limits<double>::infinity();
    for (double s = 1e-4; s < 6; s += 2e-4) {
      if (NearOccluder(o, origin + s * d, margin)) {
        marched = s;
        break;
      }
    }
    if (std::isinf(marched)) {
      EXPECT_TRUE(std::isinf(t)) << "ray " << k << " hit at " << t << " where marching found none";
    } else {
      ++hits;
      EXPECT_NEAR(t, marched, 3e-4) << "ray " << k;
    }
  }
  EXPECT_GT(hits, 1000);  // both kinds of ray were tried
  EXPECT_LT(hits, 2500);
}

TEST(Occluders, NothingHidesWhatIsBehindTheCameraOrFromInside) {
  Occluders o;
  o.capsules.push_back({{1, 0, -1}, {1, 0, 1}, 0.1});
  EXPECT_TRUE(std::isinf(FirstOccluderHit(o, {0, 0, 0}, {-1, 0, 0})));  // behind
  EXPECT_NEAR(FirstOccluderHit(o, {0, 0, 0}, {1, 0, 0}), 0.9, 1e-12);
  EXPECT_NEAR(FirstOccluderHit(o, {0, 0, 0}, {1, 0, 0}, 0.05), 0.85, 1e-12);
  EXPECT_TRUE(std::isinf(FirstOccluderHit(o, {1, 0, 0}, {1, 0, 0})));   // inside
  EXPECT_NEAR(FirstOccluderHit(o, {1, 0, 3}, {0, 0, -1}), 1.9, 1e-12);  // down the axis: the cap
  o.boxes.push_back({{-2, -1, -1}, {-1.5, 1, 1}});
  EXPECT_NEAR(FirstOccluderHit(o, {0, 0, 0}, {-1, 0, 0}), 1.5, 1e-12);
  EXPECT_TRUE(std::isinf(FirstOccluderHit(Occluders{}, {0, 0, 0}, {1, 0, 0})));
}

TEST(Occluders, WrittenFileReadsBackTheSameValues) {
  testing::TempDir dir;
  Occluders o;
  o.capsules.push_back({{1.0 / 3, 0.1, 0}, {1.0 / 3, 0.1, 2.4}, 0.03});
  o.boxes.push_back({{3, 1, 0}, {3.4, 1.3, 0.05}});
  WriteOccluders(dir / "occluders.toml", o);
  const Occluders back = ReadOccluders(dir / "occluders.toml");
  ASSERT_EQ(back.capsules.size(), 1u);
  ASSERT_EQ(back.boxes.size(), 1u);
  EXPECT_EQ(back.capsules[0].a, o.capsules[0].a);
  EXPECT_EQ(back.capsules[0].b, o.capsules[0].b);
  EXPECT_EQ(back.capsules[0].radius, 0.03);
  EXPECT_EQ(back.boxes[0].min, o.boxes[0].min);
  EXPECT_EQ(back.boxes[0].max, o.boxes[0].max);
  EXPECT_EQ(back.size(), 2u);
}

// The error of reading `path` after writing `text` to it.
std::string ErrorOf(const fs::path& path, const std::string& text) {
  {
    std::ofstream f(path);
    f << text;
  }
  return testing::ErrorOf([&] { ReadOccluders(path); });
}

TEST(Occluders, BadFilesAreNamed) {
  testing::TempDir dir;
  const fs::path f = dir / "o.toml";
  EXPECT_THAT(testing::ErrorOf([&] { ReadOccluders(dir / "none.toml"); }),
              HasSubstr("none.toml: occluders file does not exist"));
  EXPECT_THAT(ErrorOf(f, "[[capsule]\n"), HasSubstr("o.toml:1"));
  EXPECT_THAT(ErrorOf(f, "[[pole]]\na = [0, 0, 0]\n"), HasSubstr("unknown entry 'pole'"));
  EXPECT_THAT(ErrorOf(f, "[[capsule]]\na = [0, 0]\nb = [0, 0, 1]\nradius = 0.1\n"),
              HasSubstr("[[capsule]] #0: 'a' must be an array of 3 numbers"));
  EXPECT_THAT(ErrorOf(f, "[[capsule]]\na = [0, 0, 0]\nb = [0, 'x', 1]\nradius = 0.1\n"),
              HasSubstr("'b' must be an array of 3 finite numbers"));
  EXPECT_THAT(ErrorOf(f, "[[capsule]]\na = [0, 0, 0]\nb = [0, nan, 1]\nradius = 0.1\n"),
              HasSubstr("'b' must be an array of 3 finite numbers"));
  EXPECT_THAT(ErrorOf(f, "[[capsule]]\na = [0, 0, 0]\nb = [0, 0, 1]\nradius = 0\n"),
              HasSubstr("'radius' must be a positive number"));
  EXPECT_THAT(ErrorOf(f, "[[capsule]]\na = [0, 0, 0]\nb = [0, 0, 1]\n"),
              HasSubstr("'radius' must be a positive number"));
  EXPECT_THAT(ErrorOf(f, "[[box]]\nmin = [0, 0, 1]\nmax = [1, 1, 0]\n"),
              HasSubstr("[[box]] #0: 'min' must not exceed 'max'"));
  EXPECT_THAT(ErrorOf(f, "box = 3\n"), HasSubstr("'box' must be an array of tables"));
  EXPECT_EQ(ErrorOf(f, "# nothing\n"), "(no error)");  // an aviary with no occluders
}

}  // namespace
}  // namespace aviary
