#include "aviary/sim/render.h"

#include <cmath>
#include <thread>

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aviary/geometry/synthetic_rig.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

Rig SmallRig(int width = 320, int height = 200) {
  BoxRigOptions options;
  options.width = width;
  options.height = height;
  return MakeBoxRig(options);
}

// Only the effect under test: no noise, no drift, no structure shadows.
RenderOptions QuietOptions() {
  RenderOptions o;
  o.noise = false;
  o.illumination_drift = false;
  o.structure_shadows = false;
  return o;
}

// A bird centred at `centre`, axis along `direction` (normalised here).
BirdPose BirdAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& direction,
                double length = 0.17, BirdState state = BirdState::kPerched) {
  BirdPose pose;
  const Eigen::Vector3d d = direction.normalized();
  pose.head = centre + 0.42 * length * d;
  pose.tail = centre - 0.58 * length * d;
  pose.state = state;
  return pose;
}

// The body centre BirdParts uses (0.58 of the way from tail to head).
Eigen::Vector3d BodyCentre(const BirdPose& p) { return p.tail + 0.58 * (p.head - p.tail); }

int Count(const cv::Mat& ids, int value) { return cv::countNonZero(ids == value); }

// True when a perch or pole passes within `margin` of the segment from `a` to `b`.
bool StructureBetween(const AviaryScene& scene, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      double margin) {
  auto near = [&](const Cylinder& c) {
    for (int i = 0; i <= 400; ++i) {
      const Eigen::Vector3d p = a + (b - a) * (i / 400.0);
      const Eigen::Vector3d axis = c.b - c.a;
      const double s = std::clamp((p - c.a).dot(axis) / axis.squaredNorm(), 0.0, 1.0);
      if ((p - (c.a + s * axis)).norm() < c.radius + margin) return true;
    }
    return false;
  };
  for (const auto& pole : scene.poles) {
    if (near(pole)) return true;
  }
  for (const auto& perch : scene.perches) {
    if (near(perch.bar)) return true;
  }
  return false;
}

class RenderTest : public ::testing::Test {
 protected:
  Rig rig_ = SmallRig();
  AviaryScene scene_ = MakeReferenceAviary();
  std::vector<BirdIdentity> flock_ = MakeFlock(3, 1, 5);
};

TEST_F(RenderTest, SameInputsGiveIdenticalPixelsOnAnyThread) {
  const Renderer renderer(rig_, scene_, flock_, RenderOptions{}, 11);
  FramePoses poses = {BirdAt({3.0, 1.2, 1.2}, {1, 0, 0}), BirdAt({2.0, 0.8, 1.6}, {0, 1, 0}),
                      BirdAt({4.0, 1.6, 0.8}, {1, 1, 0}, 0.17, BirdState::kFlying)};
  FramePoses previous = poses;
  previous[2].head.x() -= 0.1;
  previous[2].tail.x() -= 0.1;
  cv::Mat a, b, ids_a, ids_b;
  renderer.Render(camera_t(1), frame_t(7), 0.175, poses, previous, &a, &ids_a);
  std::thread other(
      [&] { renderer.Render(camera_t(1), frame_t(7), 0.175, poses, previous, &b, &ids_b); });
  other.join();
  ASSERT_EQ(a.type(), CV_8UC3);
  ASSERT_EQ(ids_a.type(), CV_8UC1);
  EXPECT_EQ(a.size(), cv::Size(320, 200));
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(ids_a, ids_b, cv::NORM_INF), 0);
  // Another seed: other noise and textures.
  const Renderer reseeded(rig_, scene_, flock_, RenderOptions{}, 12);
  cv::Mat c;
  reseeded.Render(camera_t(1), frame_t(7), 0.175, poses, previous, &c, nullptr);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0);
}

// Rendering many frames at once in TBB tasks (as the recording writer does) gives the pixels of
// rendering them one by one: Render's thread_local scratch is not shared between tasks.
TEST(RenderConcurrency, ParallelFramesGiveTheSerialPixels) {
  const Rig rig = SmallRig(960, 600);
  const AviaryScene scene = MakeReferenceAviary();
  const std::vector<BirdIdentity> flock = MakeFlock(3, 1, 5);
  const Renderer renderer(rig, scene, flock, RenderOptions{}, 4);
  constexpr int kFrames = 12;
  std::vector<FramePoses> poses(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    poses[f] = {BirdAt({1.0 + 0.2 * f, 1.2, 0.5}, {1, 0, 0}, 0.17, BirdState::kFlying),
                BirdAt({2.0, 0.8, 1.6}, {0, 1, 0}), BirdAt({4.0, 1.6 - 0.05 * f, 0.2}, {1, 1, 0})};
  }
  const int tasks = kFrames * static_cast<int>(rig.size());
  auto render = [&](int t, cv::Mat* image) {
    const int f = t % kFrames, c = t / kFrames;
    renderer.Render(camera_t(c), frame_t(f), f / 40.0, poses[f], poses[f == 0 ? 0 : f - 1], image,
                    nullptr);
  };
  std::vector<cv::Mat> serial(tasks);
  for (int t = 0; t < tasks; ++t) render(t, &serial[t]);
  for (int repeat = 0; repeat < 3; ++repeat) {
    std::vector<cv::Mat> parallel(tasks);
    tbb::parallel_for(0, tasks, [&](int t) { render(t, &parallel[t]); },
                      tbb::simple_partitioner());
    for (int t = 0; t < tasks; ++t) {
      ASSERT_EQ(cv::norm(serial[t], parallel[t], cv::NORM_INF), 0)
          << "repeat " << repeat << ", camera " << t / kFrames << ", frame " << t % kFrames;
    }
  }
}

TEST_F(RenderTest, InstanceIdAtProjectedBodyCentreIsThatBird) {
  const Renderer renderer(rig_, scene_, flock_, QuietOptions(), 1);
  const FramePoses poses = {BirdAt({4.2, 1.3, 1.1}, {1, 0.3, 0}),
                            BirdAt({1.5, 0.9, 0.9}, {0, 1, 0}),
                            BirdAt({3.0, 1.9, 1.5}, {-1, 0, 0.2})};
  int checked = 0;
  for (std::size_t c = 0; c < rig_.size(); ++c) {
    const Camera& camera = rig_.cameras()[c];
    cv::Mat ids;
    renderer.Render(camera_t(static_cast<long>(c)), frame_t(0), 0, poses, poses, nullptr, &ids);
    for (std::size_t k = 0; k < poses.size(); ++k) {
      const Eigen::Vector3d centre = BodyCentre(poses[k]);
      if (!camera.Sees(centre) || StructureBetween(scene_, camera.CentreInWorld(), centre, 0.04)) {
        continue;
      }
      const Eigen::Vector2d px = *camera.Project(centre);
      const int id = ids.at<std::uint8_t>(static_cast<int>(std::lround(px.y())),
                                          static_cast<int>(std::lround(px.x())));
      EXPECT_EQ(id, static_cast<int>(k + 1)) << "camera " << c << " bird " << k;
      ++checked;
    }
  }
  EXPECT_GE(checked, 4);
}

// A bird absent at this frame (external trajectories cover only part of the time) is drawn
// nowhere and casts no shadow, whatever its stale coordinates; the others are unchanged.
TEST_F(RenderTest, AbsentBirdsAreNotDrawn) {
  const Renderer renderer(rig_, scene_, flock_, QuietOptions(), 1);
  FramePoses poses = {BirdAt({4.2, 1.3, 1.1}, {1, 0.3, 0}), BirdAt({1.5, 0.9, 0.9}, {0, 1, 0}),
                      BirdAt({3.0, 1.9, 1.5}, {-1, 0, 0.2})};
  FramePoses without = poses;
  without[1].present = false;
  without[1].head = without[1].tail = Eigen::Vector3d::Constant(NAN);  // not even checked
  int pixels_with = 0;
  for (std::size_t c = 0; c < rig_.size(); ++c) {
    cv::Mat ids, ids_without, image, image_without;
    renderer.Render(camera_t(static_cast<long>(c)), frame_t(3), 0.1, poses, poses, &image, &ids);
    renderer.Render(camera_t(static_cast<long>(c)), frame_t(3), 0.1, without, without,
                    &image_without, &ids_without);
    pixels_with += Count(ids, 2);
    EXPECT_EQ(Count(ids_without, 2), 0) << "camera " << c;
    EXPECT_EQ(Count(ids_without, 1), Count(ids, 1)) << "camera " << c;
  }
  EXPECT_GT(pixels_with, 50);
  // Entering the scene: no previous pose, no blur from garbage.
  FramePoses entering = poses;
  cv::Mat ids;
  EXPECT_NO_THROW(renderer.Render(camera_t(0), frame_t(4), 0.125, entering, without, nullptr, &ids));
}

TEST_F(RenderTest, PoleHidesBirdInOneViewOnly) {
  // Twice as far as the pole at (2.5, 0.72) from cam0, along the ray through it, pointing
  // away: the 6 cm pole covers the 5 cm wide bird from cam0 only.
  const Camera& cam0 = rig_.cameras()[0];
  const Eigen::Vector3d ray = Eigen::Vector3d(2.5, 0.72, 1.6) - cam0.CentreInWorld();
  const Eigen::Vector3d centre = cam0.CentreInWorld() + 2.0 * ray;
  const FramePoses poses = {BirdAt(centre, Eigen::Vector3d(ray.x(), ray.y(), 0)),
                            BirdAt({5.5, 2.2, 0.3}, {1, 0, 0}), BirdAt({5.5, 0.2, 0.3}, {1, 0, 0})};
  const Renderer renderer(rig_, scene_, flock_, QuietOptions(), 1);
  cv::Mat ids;
  renderer.Render(camera_t(0), frame_t(0), 0, poses, poses, nullptr, &ids);
  EXPECT_EQ(Count(ids, 1), 0);
  int seen_elsewhere = 0;
  for (long c = 1; c < 4; ++c) {
    renderer.Render(camera_t(c), frame_t(0), 0, poses, poses, nullptr, &ids);
    seen_elsewhere = std::max(seen_elsewhere, Count(ids, 1));
  }
  EXPECT_GT(seen_elsewhere, 15);
  // Without poles the same bird is in cam0's map: the pole hid it, not the framing.
  AviaryGeometryOptions no_poles;
  no_poles.poles = false;
  const Renderer open(rig_, MakeReferenceAviary(no_poles), flock_, QuietOptions(), 1);
  open.Render(camera_t(0), frame_t(0), 0, poses, poses, nullptr, &ids);
  EXPECT_GT(Count(ids, 1), 5);
}

TEST_F(RenderTest, NearerBirdWinsWhereTwoOverlap) {
  const Camera& cam = rig_.cameras()[1];
  const Eigen::Vector3d target(3.0, 1.2, 1.2);
  const Eigen::Vector3d dir = (target - cam.CentreInWorld()).normalized();
  const Eigen::Vector3d near_point = cam.CentreInWorld() + 2.0 * dir;
  const Eigen::Vector3d far_point = cam.CentreInWorld() + 2.6 * dir;
  ASSERT_FALSE(StructureBetween(scene_, cam.CentreInWorld(), far_point, 0.05));
  const Renderer renderer(rig_, scene_, flock_, QuietOptions(), 1);
  const Eigen::Vector2d px = *cam.Project(near_point);
  const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
  for (const bool first_near : {true, false}) {
    const FramePoses poses = {BirdAt(first_near ? near_point : far_point, {0, 1, 0}),
                              BirdAt(first_near ? far_point : near_point, {0, 1, 0}),
                              BirdAt({0.5, 2.0, 0.3}, {1, 0, 0})};
    cv::Mat ids;
    renderer.Render(camera_t(1), frame_t(0), 0, poses, poses, nullptr, &ids);
    EXPECT_EQ(ids.at<std::uint8_t>(y, x), first_near ? 1 : 2);
    // The far bird is larger than its visible part: it peeks out around the near one.
    const int near_id = first_near ? 1 : 2, far_id = first_near ? 2 : 1;
    EXPECT_GT(Count(ids, near_id), Count(ids, far_id));
  }
}

// Pixels darker than the bird-free render by more than 6 grey levels (and not bird).
cv::Mat ShadowMask(const cv::Mat& with, const cv::Mat& without, const cv::Mat& ids) {
  cv::Mat grey_with, grey_without, diff;
  cv::Mat w16, wo16;
  with.convertTo(w16, CV_16SC3);
  without.convertTo(wo16, CV_16SC3);
  cv::Mat delta = wo16 - w16;
  std::vector<cv::Mat> channels;
  cv::split(delta, channels);
  cv::Mat mask = (channels[0] > 6) & (channels[1] > 6) & (channels[2] > 6) & (ids == 0);
  return mask;
}

TEST_F(RenderTest, BirdShadowLiesWhereTheLightCastsItAndMoves) {
  const Rig rig = SmallRig(640, 400);
  RenderOptions options = QuietOptions();
  options.sun_azimuth_rate_deg_per_s = 1.0;  // quick enough to see in 30 s
  options.shadow_softness_px = 1;
  const Renderer renderer(rig, scene_, flock_, options, 1);
  const FramePoses poses = {BirdAt({4.9, 1.0, 0.5}, {1, 0, 0}), BirdAt({0.3, 0.3, 2.2}, {1, 0, 0}),
                            BirdAt({0.3, 2.1, 2.2}, {1, 0, 0})};
  FramePoses away = poses;
  away[0] = BirdAt({0.3, 1.2, 2.2}, {1, 0, 0});  // out of cam0's view and far from its shadow
  const Camera& cam = rig.cameras()[0];
  cv::Point2d centroid[2];
  for (int i = 0; i < 2; ++i) {
    const double t = i * 30.0;
    cv::Mat with, without, ids;
    renderer.Render(camera_t(0), frame_t(0), t, poses, poses, &with, &ids);
    renderer.Render(camera_t(0), frame_t(0), t, away, away, &without, nullptr);
    const cv::Mat mask = ShadowMask(with, without, ids);
    ASSERT_GT(cv::countNonZero(mask), 20) << "t = " << t;
    const cv::Moments m = cv::moments(mask, true);
    centroid[i] = {m.m10 / m.m00, m.m01 / m.m00};
    // The body's shadow centre: along the light from the body centre down to the floor.
    const Eigen::Vector3d light = renderer.LightDirection(t);
    const Eigen::Vector3d body = BodyCentre(poses[0]);
    const Eigen::Vector3d on_floor = body + (-body.z() / light.z()) * light;
    const Eigen::Vector2d expected = *cam.Project(on_floor);
    EXPECT_NEAR(centroid[i].x, expected.x(), 4.0) << "t = " << t;
    EXPECT_NEAR(centroid[i].y, expected.y(), 4.0) << "t = " << t;
  }
  EXPECT_GT(cv::norm(centroid[1] - centroid[0]), 3.0);
}

TEST_F(RenderTest, NoiseIsGaussianWithTheStatedSigmaAndChangesPerFrame) {
  RenderOptions noisy = QuietOptions();
  noisy.noise = true;
  noisy.noise_sigma = 3.0;
  const Renderer with(rig_, scene_, flock_, noisy, 2);
  const Renderer without(rig_, scene_, flock_, QuietOptions(), 2);
  const FramePoses poses = {BirdAt({3, 1.2, 1.2}, {1, 0, 0}), BirdAt({2, 1, 1}, {1, 0, 0}),
                            BirdAt({4, 1, 1}, {1, 0, 0})};
  cv::Mat a, b, clean;
  with.Render(camera_t(2), frame_t(3), 0, poses, poses, &a, nullptr);
  with.Render(camera_t(2), frame_t(4), 0, poses, poses, &b, nullptr);
  without.Render(camera_t(2), frame_t(3), 0, poses, poses, &clean, nullptr);
  cv::Mat a16, clean16, b16;
  a.convertTo(a16, CV_32F);
  b.convertTo(b16, CV_32F);
  clean.convertTo(clean16, CV_32F);
  // Away from saturation the noise is unclipped: its spread is sigma, its tails 4 sigma.
  const cv::Mat unsaturated = (clean > 20) & (clean < 235);
  const cv::Mat diff = (a16 - clean16);
  cv::Scalar mean, stddev;
  cv::meanStdDev(diff.reshape(1), mean, stddev, unsaturated.reshape(1));
  EXPECT_NEAR(stddev[0], 3.0, 0.3);
  EXPECT_NEAR(mean[0], 0.0, 0.1);
  EXPECT_LE(cv::norm(diff, cv::NORM_INF), 12.0 + 0.5);
  // Frame 4's noise is another draw: the two frames' noise is uncorrelated.
  const cv::Mat other = b16 - clean16;
  const double correlation = diff.dot(other) / std::sqrt(diff.dot(diff) * other.dot(other));
  EXPECT_LT(std::abs(correlation), 0.05);
}

TEST_F(RenderTest, IlluminationDriftScalesTheFramePerCamera) {
  RenderOptions drifting = QuietOptions();
  drifting.illumination_drift = true;
  const Renderer renderer(rig_, scene_, flock_, drifting, 3);
  const FramePoses poses = {BirdAt({3, 1.2, 1.2}, {1, 0, 0}), BirdAt({2, 1, 1}, {1, 0, 0}),
                            BirdAt({4, 1, 1}, {1, 0, 0})};
  RenderOptions shadowless = drifting;
  shadowless.shadows = false;
  const Renderer flat(rig_, scene_, flock_, shadowless, 3);
  cv::Mat t0, t1;
  flat.Render(camera_t(0), frame_t(0), 0, poses, poses, &t0, nullptr);
  flat.Render(camera_t(0), frame_t(0), 75, poses, poses, &t1, nullptr);
  const double g0 = flat.IlluminationGain(camera_t(0), 0),
               g1 = flat.IlluminationGain(camera_t(0), 75);
  EXPECT_GT(std::abs(g1 - g0), 0.03);
  EXPECT_NEAR(cv::mean(t1)[1] / cv::mean(t0)[1], g1 / g0, 0.03);
  // Cameras drift at their own phases.
  EXPECT_GT(std::abs(renderer.IlluminationGain(camera_t(0), 0) -
                     renderer.IlluminationGain(camera_t(1), 0)),
            1e-3);
}

TEST_F(RenderTest, MotionBlurSpreadsAFlyingBirdIntoPartialPixels) {
  const Rig rig = SmallRig(480, 300);
  RenderOptions blur = QuietOptions();
  blur.wings = false;
  RenderOptions sharp = blur;
  sharp.motion_blur = false;
  const Renderer blurred(rig, scene_, flock_, blur, 4), crisp(rig, scene_, flock_, sharp, 4);
  FramePoses poses = {BirdAt({3.4, 1.2, 1.3}, {1, 0, 0}, 0.17, BirdState::kFlying),
                      BirdAt({0.3, 0.3, 2.2}, {1, 0, 0}), BirdAt({0.3, 2.1, 2.2}, {1, 0, 0})};
  FramePoses previous = poses;
  previous[0].head -= Eigen::Vector3d(0, 0.15, 0);  // across cam1's view
  previous[0].tail -= Eigen::Vector3d(0, 0.15, 0);
  cv::Mat a, b, ids_a, ids_b;
  blurred.Render(camera_t(1), frame_t(1), 0, poses, previous, &a, &ids_a);
  crisp.Render(camera_t(1), frame_t(1), 0, poses, previous, &b, &ids_b);
  const cv::Rect box = cv::boundingRect(ids_b == 1);
  ASSERT_GT(box.area(), 20);
  const cv::Rect blur_box = cv::boundingRect(ids_a == 1);
  EXPECT_GT(blur_box.width, box.width + 5);  // the streak is longer than the bird
  // The sharp bird is in the streak's instance pixels at the exposure's end.
  EXPECT_GT(cv::countNonZero((ids_a == 1) & (ids_b == 1)), 0.25 * Count(ids_b, 1));
}

TEST_F(RenderTest, BandsShowFromBesideAndBelowNotFromAbove) {
  // Two cameras of the reference intrinsics: one low, beside the bird; one straight above.
  const Camera& reference = SmallRig(640, 400).cameras()[0];
  const Eigen::Vector3d bird(2.9, 1.2, 0.65);
  const Rig rig(
      {Camera("beside", reference.intrinsics(), CamFromWorldLookingAt({2.9, 0.1, 0.3}, bird)),
       Camera("above", reference.intrinsics(),
              CamFromWorldLookingAt({2.9, 1.2, 2.3}, bird, Eigen::Vector3d::UnitX()))});
  RenderOptions with_bands = QuietOptions(), no_bands = QuietOptions();
  no_bands.leg_bands = false;
  const Renderer a(rig, scene_, flock_, with_bands, 5), b(rig, scene_, flock_, no_bands, 5);
  const FramePoses poses = {BirdAt(bird, {1, 0, 0}), BirdAt({0.3, 0.3, 2.2}, {1, 0, 0}),
                            BirdAt({0.3, 2.1, 2.2}, {1, 0, 0})};
  auto band_pixels = [&](long camera) {
    cv::Mat x, y;
    a.Render(camera_t(camera), frame_t(0), 0, poses, poses, &x, nullptr);
    b.Render(camera_t(camera), frame_t(0), 0, poses, poses, &y, nullptr);
    cv::Mat diff;
    cv::absdiff(x, y, diff);
    return cv::countNonZero(diff.reshape(1) > 10);
  };
  EXPECT_GT(band_pixels(0), 10);
  EXPECT_EQ(band_pixels(1), 0);
}

TEST_F(RenderTest, CamouflagedFemalesAreCloserToTheFloorColour) {
  RenderOptions camo = QuietOptions(), plain = QuietOptions();
  plain.camouflage_females = false;
  camo.colour_jitter = plain.colour_jitter = 0;
  const Renderer a(rig_, scene_, flock_, camo, 6), b(rig_, scene_, flock_, plain, 6);
  // Bird 2 is female (MakeFlock: males first), on the floor in cam0's view.
  const FramePoses poses = {BirdAt({0.3, 0.3, 2.2}, {1, 0, 0}), BirdAt({0.3, 2.1, 2.2}, {1, 0, 0}),
                            BirdAt({4.5, 1.6, 0.05}, {1, 0.2, 0})};
  auto contrast = [&](const Renderer& r) {
    cv::Mat image, ids;
    r.Render(camera_t(0), frame_t(0), 0, poses, poses, &image, &ids);
    cv::Mat ring;
    cv::dilate(ids == 3, ring, cv::Mat(), cv::Point(-1, -1), 4);
    ring &= (ids == 0);
    return cv::norm(cv::mean(image, ids == 3) - cv::mean(image, ring));
  };
  EXPECT_LT(contrast(a), 0.6 * contrast(b));
}

TEST_F(RenderTest, BadPosesAndOptionsAreInputErrors) {
  const Renderer renderer(rig_, scene_, flock_, QuietOptions(), 1);
  FramePoses poses = {BirdAt({3, 1, 1}, {1, 0, 0}), BirdAt({2, 1, 1}, {1, 0, 0}),
                      BirdAt({4, 1, 1}, {1, 0, 0})};
  cv::Mat image;
  FramePoses short_poses(poses.begin(), poses.begin() + 2);
  EXPECT_THROW(
      renderer.Render(camera_t(0), frame_t(0), 0, short_poses, short_poses, &image, nullptr),
      InputError);
  FramePoses nan = poses;
  nan[1].head.y() = std::nan("");
  EXPECT_THROW(renderer.Render(camera_t(0), frame_t(0), 0, nan, poses, &image, nullptr),
               InputError);
  FramePoses degenerate = poses;
  degenerate[0].tail = degenerate[0].head;
  EXPECT_THROW(renderer.Render(camera_t(0), frame_t(0), 0, poses, degenerate, &image, nullptr),
               InputError);
  EXPECT_THROW(renderer.Render(camera_t(99), frame_t(0), 0, poses, poses, &image, nullptr),
               InputError);
  RenderOptions bad;
  bad.blur_samples = 0;
  EXPECT_THROW(Renderer(rig_, scene_, flock_, bad, 1), InputError);
  bad = RenderOptions{};
  bad.shadow_strength = 1.5;
  try {
    bad.Check();
    FAIL() << "shadow_strength 1.5 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shadow_strength"), std::string::npos);
  }
}

}  // namespace
}  // namespace aviary
