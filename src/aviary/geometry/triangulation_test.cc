#include "aviary/geometry/triangulation.h"

#include <gtest/gtest.h>

#include <random>

#include "aviary/geometry/synthetic_rig.h"

namespace aviary {
namespace {

Rig TestRig() {
  BoxRigOptions options;
  options.width = 960;
  options.height = 600;
  options.distortion = {-0.2, 0.05, 0.001, -0.0005, 0.0};
  return MakeBoxRig(options);
}

TEST(TriangulateDlt, NoiselessPointsFromTwoAndAllViewsAreExact) {
  const Rig rig = TestRig();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(0.2, 5.8), uy(0.2, 2.2), uz(0.2, 2.2);
  int tested = 0;
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector3d x(ux(rng), uy(rng), uz(rng));
    const auto seeing = rig.CamerasSeeing(x);
    if (seeing.size() < 2) continue;
    std::vector<TriangulationView> views;
    for (camera_t c : seeing) views.push_back({&rig.camera(c), *rig.camera(c).Project(x)});
    const auto all = TriangulateDlt(views);
    ASSERT_TRUE(all.ok()) << ToString(all.status);
    EXPECT_LT((all.point_in_world - x).norm(), 1e-9);
    EXPECT_LT(all.max_reprojection_error, 1e-6);
    const auto two = TriangulateDlt(*views[0].camera, views[0].pixel, *views[1].camera,
                                    views[1].pixel);
    ASSERT_TRUE(two.ok());
    EXPECT_LT((two.point_in_world - x).norm(), 1e-9);
    ++tested;
  }
  EXPECT_GT(tested, 200);
}

TEST(TriangulateDlt, NoisyPixelsGiveSmallErrorAndHonestReprojection) {
  const Rig rig = TestRig();
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.5);
  const Eigen::Vector3d x(3.0, 1.2, 1.5);
  std::vector<TriangulationView> views;
  for (camera_t c : rig.CamerasSeeing(x)) {
    views.push_back({&rig.camera(c), *rig.camera(c).Project(x) + Eigen::Vector2d(noise(rng), noise(rng))});
  }
  ASSERT_GE(views.size(), 3u);
  const auto result = TriangulateDlt(views);
  ASSERT_TRUE(result.ok());
  EXPECT_LT((result.point_in_world - x).norm(), 0.01);  // 0.5 px at ~3 m is a few mm
  EXPECT_GT(result.rms_reprojection_error, 0.05);
  EXPECT_LT(result.rms_reprojection_error, 1.5);
}

Camera ForwardCamera(const std::string& name, double x) {
  Intrinsics in;
  in.width = 640;
  in.height = 480;
  in.fx = in.fy = 500;
  in.cx = 319.5;
  in.cy = 239.5;
  Rigid3 pose;  // looking along +z
  pose.translation = Eigen::Vector3d(-x, 0, 0);
  return Camera(name, in, pose);
}

TEST(TriangulateDlt, ParallelRaysAreReported) {
  const Camera a = ForwardCamera("a", 0.0), b = ForwardCamera("b", 1.0);
  const Eigen::Vector2d principal(319.5, 239.5);  // both rays along +z: meet at infinity
  const auto result = TriangulateDlt(a, principal, b, principal);
  EXPECT_EQ(result.status, TriangulationStatus::kParallelRays);
  EXPECT_LT(result.max_ray_angle_rad, 1e-12);
}

TEST(TriangulateDlt, PointBehindTheCamerasIsReported) {
  const Camera a = ForwardCamera("a", 0.0), b = ForwardCamera("b", 1.0);
  // Rays that diverge in front of the cameras meet only behind them, at (0.5, 0, -5).
  const auto result =
      TriangulateDlt(a, a.PixelFromNormalized({-0.1, 0}), b, b.PixelFromNormalized({0.1, 0}));
  EXPECT_EQ(result.status, TriangulationStatus::kBehindCamera);
}

TEST(TriangulateDlt, FewerThanTwoViewsAreReported) {
  const Camera a = ForwardCamera("a", 0.0);
  EXPECT_EQ(TriangulateDlt({{&a, {1, 2}}}).status, TriangulationStatus::kTooFewViews);
  EXPECT_EQ(TriangulateDlt({}).status, TriangulationStatus::kTooFewViews);
}

}  // namespace
}  // namespace aviary
