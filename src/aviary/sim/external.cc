#include "aviary/sim/external.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "aviary/util/csv.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

struct Sample {
  double t;
  Eigen::Vector3d x;
  int line;
};

}  // namespace

ExternalTrajectories LoadExternalTrajectories(const std::filesystem::path& path, double fps,
                                              const Eigen::Vector3d& aviary_size,
                                              const ExternalTrajectoryOptions& options) {
  if (!(fps > 0)) ThrowInput("fps must be > 0");
  CsvReader csv(path, {"t", "x", "y", "z"});
  if (!csv.HasColumn("id") && !csv.HasColumn("bird_id")) {
    ThrowInput("{}: missing column 'id' (or 'bird_id')", path.string());
  }
  const int id_col = csv.Column(csv.HasColumn("id") ? "id" : "bird_id");
  const int t_col = csv.Column("t"), x_col = csv.Column("x"), y_col = csv.Column("y"),
            z_col = csv.Column("z");
  std::map<long, std::vector<Sample>> by_id;
  while (csv.Next()) {
    by_id[csv.Int(id_col)].push_back(
        {csv.Double(t_col), {csv.Double(x_col), csv.Double(y_col), csv.Double(z_col)}, csv.line()});
  }
  if (by_id.empty()) ThrowInput("{}: no trajectory samples", path.string());
  double t_min = INFINITY, t_max = -INFINITY;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (auto& [id, samples] : by_id) {
    std::stable_sort(samples.begin(), samples.end(),
                     [](const Sample& a, const Sample& b) { return a.t < b.t; });
    for (std::size_t i = 1; i < samples.size(); ++i) {
      if (samples[i].t == samples[i - 1].t) {
        ThrowInput("{}:{}: id {} has two samples at t = {} (lines {} and {})", path.string(),
                   samples[i].line, id, samples[i].t, samples[i - 1].line, samples[i].line);
      }
    }
    for (const auto& s : samples) {
      t_min = std::min(t_min, s.t);
      t_max = std::max(t_max, s.t);
      lo = lo.cwiseMin(s.x);
      hi = hi.cwiseMax(s.x);
    }
  }
  ExternalTrajectories out;
  if (options.fit_volume) {
    const Eigen::Vector3d room = aviary_size.array() - 2 * options.margin_m;
    if ((room.array() <= 0).any()) ThrowInput("--fit-volume: the margin leaves no room");
    const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-9);
    out.scale = (room.array() / extent.array()).minCoeff();
    out.offset = aviary_size / 2 - out.scale * (lo + hi) / 2;
  } else {
    for (const auto& [id, samples] : by_id) {
      for (const auto& s : samples) {
        if ((s.x.array() < 0).any() || (s.x.array() > aviary_size.array()).any()) {
          ThrowInput("{}:{}: id {} at ({}, {}, {}) lies outside the {} x {} x {} m aviary; use "
                     "--fit-volume to scale the trajectories into it",
                     path.string(), s.line, id, s.x.x(), s.x.y(), s.x.z(), aviary_size.x(),
                     aviary_size.y(), aviary_size.z());
        }
      }
    }
  }
  double span = t_max - t_min;
  if (options.max_duration_s > 0) span = std::min(span, options.max_duration_s);
  const long frames = static_cast<long>(std::floor(span * fps + 1e-9)) + 1;
  const std::size_t n = by_id.size();
  out.poses.assign(frames, FramePoses(n));
  std::size_t bird = 0;
  for (const auto& [id, samples] : by_id) {
    out.source_ids.push_back(id);
    std::size_t k = 0;
    Eigen::Vector3d forward = Eigen::Vector3d::UnitX();
    long run_start = -1;
    auto close_run = [&](long last_frame) {
      if (run_start >= 0 && last_frame > run_start) {
        TruePeriod p;
        p.bird = bird_t(static_cast<long>(bird));
        p.stationary = false;
        p.start = frame_t(run_start);
        p.end = frame_t(last_frame);
        out.periods.push_back(p);
      }
      run_start = -1;
    };
    for (long f = 0; f < frames; ++f) {
      const double t = t_min + f / fps;
      BirdPose& pose = out.poses[f][bird];
      while (k + 1 < samples.size() && samples[k + 1].t < t) ++k;
      const bool inside = t >= samples.front().t && t <= samples.back().t &&
                          (samples.size() == 1 || k + 1 < samples.size());
      const bool gap = inside && samples.size() > 1 && samples[k + 1].t - samples[k].t > options.max_gap_s;
      if (!inside || gap || samples.size() == 1) {
        pose.present = false;
        close_run(f - 1);
        continue;
      }
      const Sample& a = samples[k];
      const Sample& b = samples[k + 1];
      const double u = (t - a.t) / (b.t - a.t);
      const Eigen::Vector3d centre = out.scale * (a.x + u * (b.x - a.x)) + out.offset;
      const Eigen::Vector3d velocity = out.scale * (b.x - a.x) / (b.t - a.t);
      if (velocity.norm() > 0.2) forward = velocity.normalized();
      constexpr double kLength = 0.3;  // a jackdaw, head to tail tip
      pose.head = centre + forward * 0.38 * kLength;
      pose.tail = centre - forward * 0.55 * kLength;
      pose.state = velocity.norm() > 0.5 ? BirdState::kFlying : BirdState::kPerched;
      pose.present = true;
      if (run_start < 0) run_start = f;
    }
    close_run(frames - 1);
    ++bird;
  }
  return out;
}

}  // namespace aviary
