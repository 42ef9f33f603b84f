// Geometry kernels the reconstruction stage calls millions of times per minute of video:
// undistorting mask pixels and triangulating pixel pairs. Each Aviary kernel runs beside
// the OpenCV routine that does the same job, so that the printed ratio is measured in one
// process on one machine.
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>

#include "aviary/geometry/synthetic_rig.h"
#include "aviary/geometry/triangulation.h"

namespace aviary {
namespace {

constexpr int kPoints = 2000;  // the per-mask pixel cap of the detector

const Rig& BenchRig() {
  static const Rig rig = [] {
    BoxRigOptions options;
    options.distortion = {-0.2, 0.08, 5e-4, -4e-4, 0.01};
    return MakeBoxRig(options);
  }();
  return rig;
}

std::vector<Eigen::Vector3d> ScenePoints() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(1.5, 4.5), uy(0.6, 1.8), uz(0.6, 1.8);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < kPoints; ++i) points.emplace_back(ux(rng), uy(rng), uz(rng));
  return points;
}

std::vector<Eigen::Vector2d> PixelsIn(const Camera& camera) {
  std::vector<Eigen::Vector2d> pixels;
  for (const auto& x : ScenePoints()) pixels.push_back(*camera.Project(x));
  return pixels;
}

void BM_UndistortAviary(benchmark::State& state) {
  const Camera& camera = BenchRig().cameras()[0];
  const auto pixels = PixelsIn(camera);
  for (auto _ : state) {
    for (const auto& p : pixels) benchmark::DoNotOptimize(camera.UndistortPixel(p));
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_UndistortAviary);

void BM_UndistortOpenCv(benchmark::State& state) {
  const Camera& camera = BenchRig().cameras()[0];
  const Intrinsics& in = camera.intrinsics();
  const cv::Matx33d k(in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  const std::vector<double> d(in.distortion.begin(), in.distortion.end());
  std::vector<cv::Point2d> pixels, out;
  for (const auto& p : PixelsIn(camera)) pixels.emplace_back(p.x(), p.y());
  // Enough iterations to reach our accuracy (OpenCV's default, 5, leaves ~1e-3 px).
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-12);
  for (auto _ : state) {
    cv::undistortPoints(pixels, out, k, d, cv::noArray(), k, criteria);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_UndistortOpenCv);

void BM_TriangulateAviary(benchmark::State& state) {
  const int views = static_cast<int>(state.range(0));
  const Rig& rig = BenchRig();
  std::vector<std::vector<TriangulationView>> sets;
  for (const auto& x : ScenePoints()) {
    std::vector<TriangulationView> obs;
    for (int c = 0; c < views; ++c) obs.push_back({&rig.cameras()[c], *rig.cameras()[c].Project(x)});
    sets.push_back(std::move(obs));
  }
  for (auto _ : state) {
    for (const auto& obs : sets) benchmark::DoNotOptimize(TriangulateDlt(obs));
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_TriangulateAviary)->Arg(2)->Arg(8);

void BM_TriangulateOpenCv(benchmark::State& state) {
  // cv::triangulatePoints: two views, points already undistorted (it has no distortion model).
  const Rig& rig = BenchRig();
  cv::Mat p[2];
  std::vector<cv::Point2d> pixels[2];
  for (int c = 0; c < 2; ++c) {
    const Camera& camera = rig.cameras()[c];
    const Intrinsics& in = camera.intrinsics();
    Eigen::Matrix<double, 3, 4> rt;
    rt << camera.cam_from_world().rotation, camera.cam_from_world().translation;
    Eigen::Matrix3d k;
    k << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1;
    const Eigen::Matrix<double, 3, 4> projection = k * rt;
    p[c] = cv::Mat(3, 4, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 4; ++q) p[c].at<double>(r, q) = projection(r, q);
    for (const auto& x : ScenePoints()) {
      const auto u = *camera.UndistortPixel(*camera.Project(x));
      pixels[c].emplace_back(u.x(), u.y());
    }
  }
  cv::Mat out;
  for (auto _ : state) {
    cv::triangulatePoints(p[0], p[1], pixels[0], pixels[1], out);
    benchmark::DoNotOptimize(out.data);
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_TriangulateOpenCv);

}  // namespace
}  // namespace aviary

BENCHMARK_MAIN();
