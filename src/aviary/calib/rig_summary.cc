#include "aviary/calib/rig_summary.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace aviary {
namespace {

double Degrees(double radians) { return radians * 180.0 / std::numbers::pi; }

// Sample points of a camera's view: rays through a pixel grid at log-spaced depths.
std::vector<Eigen::Vector3d> ViewSamples(const Camera& camera, double max_depth,
                                         const RigSummaryOptions& options) {
  std::vector<Eigen::Vector3d> points;
  for (int r = 0; r < options.grid_rows; ++r) {
    for (int c = 0; c < options.grid_columns; ++c) {
      const Eigen::Vector2d pixel((c + 0.5) * camera.width() / options.grid_columns - 0.5,
                                  (r + 0.5) * camera.height() / options.grid_rows - 0.5);
      const auto ray = camera.Unproject(pixel);
      if (!ray) continue;
      const double cos_axis = ray->direction.dot(camera.ViewDirectionInWorld());
      for (int k = 0; k < options.depth_samples; ++k) {
        const double t = options.depth_samples == 1 ? 1.0 : k / (options.depth_samples - 1.0);
        const double depth = options.min_depth * std::pow(max_depth / options.min_depth, t);
        points.push_back(ray->origin + (depth / cos_axis) * ray->direction);
      }
    }
  }
  return points;
}

}  // namespace

RigSummary SummarizeRig(const Rig& rig, const RigSummaryOptions& options) {
  RigSummary summary;
  double diameter = 0;
  for (const Camera& a : rig.cameras()) {
    for (const Camera& b : rig.cameras()) {
      diameter = std::max(diameter, (a.CentreInWorld() - b.CentreInWorld()).norm());
    }
  }
  summary.max_depth_used = options.max_depth > 0 ? options.max_depth : std::max(1.0, 2 * diameter);
  for (const Camera& camera : rig.cameras()) {
    const Intrinsics& in = camera.intrinsics();
    CameraSummary s;
    s.name = camera.name();
    s.width = in.width;
    s.height = in.height;
    s.fx = in.fx;
    s.fy = in.fy;
    // Field of view from the undistorted edge midpoints.
    const auto left = camera.NormalizedFromPixel({-0.5, in.cy});
    const auto right = camera.NormalizedFromPixel({in.width - 0.5, in.cy});
    const auto top = camera.NormalizedFromPixel({in.cx, -0.5});
    const auto bottom = camera.NormalizedFromPixel({in.cx, in.height - 0.5});
    if (left && right) s.horizontal_fov_deg = Degrees(std::atan(right->x()) - std::atan(left->x()));
    if (top && bottom) s.vertical_fov_deg = Degrees(std::atan(bottom->y()) - std::atan(top->y()));
    s.centre = camera.CentreInWorld();
    s.view_direction = camera.ViewDirectionInWorld();
    summary.cameras.push_back(s);
  }
  std::vector<std::vector<Eigen::Vector3d>> samples;
  for (const Camera& camera : rig.cameras()) {
    samples.push_back(ViewSamples(camera, summary.max_depth_used, options));
  }
  auto fraction_seen = [&](std::size_t from, std::size_t by) {
    const auto& points = samples[from];
    if (points.empty()) return 0.0;
    const Camera& camera = rig.cameras()[by];
    const auto seen = std::count_if(points.begin(), points.end(),
                                    [&](const Eigen::Vector3d& p) { return camera.Sees(p); });
    return static_cast<double>(seen) / static_cast<double>(points.size());
  };
  for (std::size_t i = 0; i < rig.size(); ++i) {
    for (std::size_t j = i + 1; j < rig.size(); ++j) {
      PairSummary p;
      p.a = camera_t(static_cast<camera_t::value_type>(i));
      p.b = camera_t(static_cast<camera_t::value_type>(j));
      p.baseline_m = (rig.cameras()[i].CentreInWorld() - rig.cameras()[j].CentreInWorld()).norm();
      p.a_seen_by_b = fraction_seen(i, j);
      p.b_seen_by_a = fraction_seen(j, i);
      summary.pairs.push_back(p);
    }
  }
  return summary;
}

std::string FormatRigSummary(const RigSummary& summary) {
  std::string out = fmt::format("{} cameras\n", summary.cameras.size());
  out += fmt::format("{:<12} {:>11} {:>9} {:>9} {:>13} {:>26} {:>23}\n", "camera", "resolution",
                     "fx", "fy", "fov (h x v)", "centre (m)", "view direction");
  for (const auto& c : summary.cameras) {
    out += fmt::format("{:<12} {:>11} {:>9.2f} {:>9.2f} {:>13} {:>26} {:>23}\n", c.name,
                       fmt::format("{}x{}", c.width, c.height), c.fx, c.fy,
                       fmt::format("{:.1f} x {:.1f}", c.horizontal_fov_deg, c.vertical_fov_deg),
                       fmt::format("({:.3f}, {:.3f}, {:.3f})", c.centre.x(), c.centre.y(), c.centre.z()),
                       fmt::format("({:.3f}, {:.3f}, {:.3f})", c.view_direction.x(),
                                   c.view_direction.y(), c.view_direction.z()));
  }
  out += fmt::format("\ncamera pairs (overlap sampled to {:.1f} m along each ray)\n",
                     summary.max_depth_used);
  out += fmt::format("{:<12} {:<12} {:>12} {:>10} {:>10} {:>8}\n", "a", "b", "baseline (m)",
                     "a seen by b", "b seen by a", "overlap");
  for (const auto& p : summary.pairs) {
    out += fmt::format("{:<12} {:<12} {:>12.3f} {:>10.1f}% {:>10.1f}% {:>8}\n",
                       summary.cameras[p.a.value()].name, summary.cameras[p.b.value()].name,
                       p.baseline_m, 100 * p.a_seen_by_b, 100 * p.b_seen_by_a,
                       p.overlap() ? "yes" : "no");
  }
  return out;
}

}  // namespace aviary
