#include "aviary/geometry/epipolar.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "aviary/geometry/synthetic_rig.h"

namespace aviary {
namespace {

TEST(Epipolar, TrueCorrespondencesHaveZeroDistance) {
  BoxRigOptions options;
  options.distortion = {-0.25, 0.08, 0.0005, 0.0007, 0.0};
  const Rig rig = MakeBoxRig(options);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(0.2, 5.8), uy(0.2, 2.2), uz(0.2, 2.2);
  int pairs = 0;
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector3d x(ux(rng), uy(rng), uz(rng));
    const auto seeing = rig.CamerasSeeing(x);
    for (std::size_t i = 0; i < seeing.size(); ++i) {
      for (std::size_t j = 0; j < seeing.size(); ++j) {
        if (i == j) continue;
        const Camera& a = rig.camera(seeing[i]);
        const Camera& b = rig.camera(seeing[j]);
        const auto d = EpipolarDistance(a, b, *a.Project(x), *b.Project(x));
        ASSERT_TRUE(d);
        EXPECT_LT(*d, 1e-7);
        ++pairs;
      }
    }
  }
  EXPECT_GT(pairs, 500);
}

TEST(Epipolar, DistanceIsInPixelsPerpendicularToTheLine) {
  Intrinsics in;
  in.width = 640;
  in.height = 480;
  in.fx = in.fy = 500;
  in.cx = 319.5;
  in.cy = 239.5;
  Rigid3 b_pose;  // b is 1 m to the right of a: epipolar lines are horizontal rows
  b_pose.translation = Eigen::Vector3d(-1, 0, 0);
  const Camera a("a", in, Rigid3{}), b("b", in, b_pose);
  const Eigen::Vector3d x(0.3, -0.2, 4.0);
  const Eigen::Vector2d pb = *b.Project(x);
  EXPECT_NEAR(*EpipolarDistance(a, b, *a.Project(x), pb + Eigen::Vector2d(0, 3.0)), 3.0, 1e-9);
  EXPECT_NEAR(*EpipolarDistance(a, b, *a.Project(x), pb + Eigen::Vector2d(25.0, 0)), 0.0, 1e-9);
}

TEST(Epipolar, FundamentalMatrixAgreesWithOpenCvEightPoint) {
  const Rig rig = MakeBoxRig();
  const Camera& a = rig.camera(camera_t{0});
  const Camera& b = rig.camera(camera_t{2});
  std::vector<cv::Point2d> pa, pb;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ux(0.5, 5.5), uy(0.2, 2.2), uz(0.2, 2.2);
  while (pa.size() < 40) {
    const Eigen::Vector3d x(ux(rng), uy(rng), uz(rng));
    if (!a.Sees(x) || !b.Sees(x)) continue;
    const auto qa = *a.Project(x), qb = *b.Project(x);
    pa.emplace_back(qa.x(), qa.y());
    pb.emplace_back(qb.x(), qb.y());
  }
  cv::Mat f_cv = cv::findFundamentalMat(pa, pb, cv::FM_8POINT);
  ASSERT_EQ(f_cv.rows, 3);
  Eigen::Matrix3d theirs;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) theirs(i, j) = f_cv.at<double>(i, j);
  theirs /= theirs.norm();
  const Eigen::Matrix3d ours = FundamentalMatrix(a, b);
  const double sign = (ours.cwiseProduct(theirs).sum() < 0) ? -1.0 : 1.0;
  EXPECT_LT((ours - sign * theirs).norm(), 1e-6);
}

}  // namespace
}  // namespace aviary
