#include "aviary/geometry/camera.h"

#include <random>

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

namespace aviary {
namespace {

Camera DistortedCamera() {
  Intrinsics in;
  in.width = 1920;
  in.height = 1200;
  in.fx = 2150.5;
  in.fy = 2160.25;
  in.cx = 955.3;
  in.cy = 604.8;
  // Strong barrel distortion with tangential terms, like a 12.5 mm C-mount lens or worse.
  in.distortion = {-0.32, 0.14, 0.0012, -0.0008, -0.03};
  return Camera("c", in, CamFromWorldLookingAt({0.1, 0.2, 2.3}, {3, 1.2, 1.0}));
}

TEST(Camera, ProjectionAgreesWithOpenCv) {
  const Camera camera = DistortedCamera();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.5, 5.5), uy(0.1, 2.3), uz(0.1, 2.3);
  std::vector<cv::Point3d> points;
  std::vector<Eigen::Vector2d> ours;
  while (points.size() < 500) {
    const Eigen::Vector3d x(ux(rng), uy(rng), uz(rng));
    if (!camera.Sees(x)) continue;
    points.emplace_back(x.x(), x.y(), x.z());
    ours.push_back(*camera.Project(x));
  }
  cv::Mat r, rvec, t(3, 1, CV_64F), k(3, 3, CV_64F), dist(1, 5, CV_64F);
  cv::Mat rotation(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i) {
    t.at<double>(i) = camera.cam_from_world().translation(i);
    for (int j = 0; j < 3; ++j) {
      rotation.at<double>(i, j) = camera.cam_from_world().rotation(i, j);
      k.at<double>(i, j) = camera.intrinsics().K()(i, j);
    }
  }
  for (int i = 0; i < 5; ++i) dist.at<double>(i) = camera.intrinsics().distortion[i];
  cv::Rodrigues(rotation, rvec);
  std::vector<cv::Point2d> theirs;
  cv::projectPoints(points, rvec, t, k, dist, theirs);
  double worst = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    worst = std::max(worst, (ours[i] - Eigen::Vector2d(theirs[i].x, theirs[i].y)).norm());
  }
  EXPECT_LT(worst, 1e-6);  // Rodrigues round trip limits agreement, not our formula
}

TEST(Camera, UndistortionInvertsDistortionAcrossTheImage) {
  const Camera camera = DistortedCamera();
  double worst = 0;
  for (double u = -0.5; u <= 1919.5; u += 63.7) {
    for (double v = -0.5; v <= 1199.5; v += 41.3) {
      const auto n = camera.NormalizedFromPixel({u, v});
      ASSERT_TRUE(n.has_value()) << u << "," << v;
      worst = std::max(worst, (camera.PixelFromNormalized(*n) - Eigen::Vector2d(u, v)).norm());
    }
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Camera, UndistortionAgreesWithOpenCvIterative) {
  const Camera camera = DistortedCamera();
  std::vector<cv::Point2d> pixels = {{10, 10}, {1900, 20}, {960, 600}, {30, 1180}, {1500, 900}};
  std::vector<cv::Point2d> theirs;
  cv::Mat k(3, 3, CV_64F), dist(1, 5, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) k.at<double>(i, j) = camera.intrinsics().K()(i, j);
  for (int i = 0; i < 5; ++i) dist.at<double>(i) = camera.intrinsics().distortion[i];
  cv::undistortPoints(pixels, theirs, k, dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const auto ours = camera.NormalizedFromPixel({pixels[i].x, pixels[i].y});
    ASSERT_TRUE(ours);
    EXPECT_NEAR(ours->x(), theirs[i].x, 1e-7);
    EXPECT_NEAR(ours->y(), theirs[i].y, 1e-7);
  }
}

TEST(Camera, UnprojectedRayProjectsBackToThePixel) {
  const Camera camera = DistortedCamera();
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(3, 4), Eigen::Vector2d(1234.5, 777.25)}) {
    const auto ray = camera.Unproject(pixel);
    ASSERT_TRUE(ray);
    EXPECT_NEAR(ray->direction.norm(), 1.0, 1e-12);
    EXPECT_LT((ray->origin - camera.CentreInWorld()).norm(), 1e-12);
    for (double depth : {0.3, 2.0, 7.5}) {
      const auto back = camera.Project(ray->origin + depth * ray->direction);
      ASSERT_TRUE(back);
      EXPECT_LT((*back - pixel).norm(), 1e-8);
    }
  }
}

TEST(Camera, VisibilityRejectsBehindOutsideAndFoldedPoints) {
  const Camera camera = DistortedCamera();
  const Eigen::Vector3d centre = camera.CentreInWorld();
  const Eigen::Vector3d forward = camera.ViewDirectionInWorld();
  EXPECT_TRUE(camera.Sees(centre + 2.0 * forward));
  EXPECT_FALSE(camera.Sees(centre - 2.0 * forward));
  EXPECT_FALSE(camera.Project(centre - 2.0 * forward).has_value());
  // 64 degrees off axis: far outside a 48-degree field of view. With this barrel distortion
  // the polynomial folds such points back towards the image centre; they must not count.
  const Eigen::Vector3d right = camera.cam_from_world().rotation.row(0).transpose();
  const Eigen::Vector3d off_axis = centre + std::cos(64 * M_PI / 180) * forward + std::sin(64 * M_PI / 180) * right;
  EXPECT_FALSE(camera.Sees(off_axis));
  const Eigen::Vector2d folded = *camera.Project(off_axis);
  EXPECT_TRUE(folded.x() > -0.5 && folded.x() < 1919.5) << "test premise: folds into image";
  EXPECT_FALSE(camera.SeenPixel(off_axis).has_value());
}

// SeenPixel is Sees and Project in one: the same answer, the same pixel to the bit.
TEST(Camera, SeenPixelIsSeesAndProject) {
  const Camera camera = DistortedCamera();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coordinate(-4, 4);
  int seen = 0;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector3d x(coordinate(rng), coordinate(rng), coordinate(rng));
    const auto pixel = camera.SeenPixel(x);
    ASSERT_EQ(pixel.has_value(), camera.Sees(x)) << x.transpose();
    if (!pixel) continue;
    ++seen;
    const auto projected = camera.Project(x);
    ASSERT_TRUE(projected.has_value());
    EXPECT_EQ(pixel->x(), projected->x());
    EXPECT_EQ(pixel->y(), projected->y());
  }
  EXPECT_GT(seen, 500);  // the premise: many of the points are in view (measured: 743)
}

}  // namespace
}  // namespace aviary
