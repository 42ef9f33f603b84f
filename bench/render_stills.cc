// Renders hand-placed scenes from the reference rig at 960x600 and writes crops of them as
// PNGs for docs/sim.md: two birds perched close together, a flying bird with motion blur,
// a female on the floor, cast shadows, a bird hidden behind a pole in one view.
// Usage: render_stills OUT_DIR
#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aviary/geometry/synthetic_rig.h"
#include "aviary/sim/render.h"

namespace aviary {
namespace {

// A bird facing `heading` (radians in the xy plane) with its head at `head`, tail lower.
BirdPose Perched(const Eigen::Vector3d& head, double heading, double length,
                 BirdState state = BirdState::kPerched) {
  BirdPose pose;
  pose.head = head;
  const Eigen::Vector3d back(-std::cos(heading), -std::sin(heading), 0);
  pose.tail = head + length * (0.92 * back + Eigen::Vector3d(0, 0, -0.39));
  pose.state = state;
  return pose;
}

// Crop of `size` centred on the projection of `point` (clamped into the image).
cv::Mat CropAround(const cv::Mat& image, const Camera& camera, const Eigen::Vector3d& point,
                   cv::Size size) {
  const Eigen::Vector2d p =
      camera.Project(point).value_or(Eigen::Vector2d(image.cols / 2.0, image.rows / 2.0));
  const int x = std::clamp(static_cast<int>(p.x()) - size.width / 2, 0, image.cols - size.width);
  const int y = std::clamp(static_cast<int>(p.y()) - size.height / 2, 0, image.rows - size.height);
  return image(cv::Rect(x, y, size.width, size.height)).clone();
}

int Main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);
  BoxRigOptions rig_options;
  rig_options.width = 960;
  rig_options.height = 600;
  const Rig rig = MakeBoxRig(rig_options);
  const AviaryScene scene = MakeReferenceAviary();
  const auto flock = MakeFlock(5, 2, 7);  // birds 0, 1 male; 2, 3, 4 female
  RenderOptions options;
  options.sun_azimuth_deg = 200;  // light from the far end: shadows fall towards the cameras
  const Renderer renderer(rig, scene, flock, options, 42);

  // Central perch at x = 2.5, y = 0.8, z = 2.0 (MakeReferenceAviary): a male and a female
  // side by side; a female on the floor near a tray; a male in flight across the aviary; a
  // female on a perch behind the pole at (0.5, 0.72) as seen from cam0.
  const Eigen::Vector3d perch_top(2.5, 1.6, 2.012);
  FramePoses poses = {
      Perched(perch_top + Eigen::Vector3d(0.04, 0, 0.07), 0.3, 0.19),
      Perched({3.2, 1.3, 1.2}, 0.1, 0.19, BirdState::kFlying),
      Perched(perch_top + Eigen::Vector3d(-0.12, 0.0, 0.065), 2.6, 0.17),
      Perched({4.3, 1.6, 0.07}, 2.4, 0.17, BirdState::kFloor),
      Perched({0, 0, 0}, 0, 0.17),
  };
  const Camera& cam0 = rig.cameras()[0];
  // Twice as far as the pole, along the ray through it, pointing away: the 6 cm pole covers
  // the 5 cm wide bird in cam0 only.
  const Eigen::Vector3d pole_point(2.5, 0.72, 1.6);
  const Eigen::Vector3d ray = pole_point - cam0.CentreInWorld();
  const Eigen::Vector3d hidden = cam0.CentreInWorld() + 2.0 * ray;
  const Eigen::Vector3d away = Eigen::Vector3d(ray.x(), ray.y(), 0).normalized();
  poses[4].head = hidden;
  poses[4].tail = hidden - 0.17 * away;
  FramePoses previous = poses;
  previous[1].head -= Eigen::Vector3d(0.15, 0.02, 0.01);  // 6 m/s at 40 Hz
  previous[1].tail -= Eigen::Vector3d(0.15, 0.02, 0.01);

  auto render = [&](int camera, double time_s) {
    cv::Mat image, ids;
    renderer.Render(camera_t(camera), frame_t(100), time_s, poses, previous, &image, &ids);
    return image;
  };
  const cv::Size crop(320, 200);
  struct Still {
    const char* name;
    int camera;
    Eigen::Vector3d at;
  };
  const Still stills[] = {
      {"perched_pair", 0, perch_top},     {"flight_blur", 0, poses[1].head},
      {"female_floor", 0, poses[3].head}, {"behind_pole_cam0", 0, hidden},
      {"behind_pole_cam3", 3, hidden},
  };
  for (const Still& s : stills) {
    const cv::Mat image = render(s.camera, 0.0);
    const auto path = out / (std::string(s.name) + ".png");
    cv::imwrite(path.string(), CropAround(image, rig.cameras()[s.camera], s.at, crop));
    std::printf("wrote %s\n", path.c_str());
  }
  // Overview from a top camera, halved; and the same view two minutes later (drift).
  for (const double t : {0.0, 120.0}) {
    cv::Mat image = render(1, t), half;
    cv::resize(image, half, cv::Size(480, 300), 0, 0, cv::INTER_AREA);
    const auto path = out / fmt::format("overview_cam1_t{:03.0f}.png", t);
    cv::imwrite(path.string(), half);
    std::printf("wrote %s\n", path.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace aviary

int main(int argc, char** argv) { return aviary::Main(argc, argv); }
