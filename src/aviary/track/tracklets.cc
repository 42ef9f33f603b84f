#include "aviary/track/tracklets.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "aviary/util/error.h"
#include "aviary/util/linear_assignment.h"

namespace aviary::track_internal {
namespace {

// The fit of SmoothTracklet at index i over points [lo, hi].
void FitAt(const std::vector<TrackPoint>& raw, int i, int half, double sigma, double fps,
           Eigen::Vector3d* position, Eigen::Vector3d* velocity) {
  const int n = static_cast<int>(raw.size());
  const int lo = std::max(0, i - half), hi = std::min(n - 1, i + half);
  double sw = 0, st = 0, stt = 0;
  Eigen::Vector3d sx = Eigen::Vector3d::Zero(), stx = Eigen::Vector3d::Zero();
  for (int k = lo; k <= hi; ++k) {
    const double t = k - i;
    const double w = std::exp(-0.5 * t * t / (sigma * sigma));
    sw += w;
    st += w * t;
    stt += w * t * t;
    sx += w * raw[k].position;
    stx += w * t * raw[k].position;
  }
  const double det = sw * stt - st * st;
  if (hi == lo || det <= 1e-12 * sw * sw) {
    *position = sx / sw;
    velocity->setZero();
    return;
  }
  const Eigen::Vector3d slope = (sw * stx - st * sx) / det;  // metres per frame
  *position = (sx - st * slope) / sw;                        // the fit's value at t = 0
  *velocity = slope * fps;
}

}  // namespace

int SmoothingHalfWidth(double sigma) {
  return std::max(1, static_cast<int>(std::floor(3 * sigma)));
}

void SmoothTracklet(std::vector<TrackPoint>& points, double sigma, double fps) {
  const std::vector<TrackPoint> raw = points;
  const int half = SmoothingHalfWidth(sigma);
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    FitAt(raw, i, half, sigma, fps, &points[i].position, &points[i].velocity);
  }
}

std::optional<double> JoinCost(const TrackletEnd& end, const TrackletEnd& start,
                               const TrackerOptions& o) {
  const long long gap = start.frame - end.frame - 1;
  if (gap < 0 || gap > o.max_gap) return std::nullopt;
  const double half_dt = 0.5 * (start.frame - end.frame) / o.fps;
  const Eigen::Vector3d forward = end.position + end.velocity * half_dt;
  const Eigen::Vector3d backward = start.position - start.velocity * half_dt;
  const double distance = (forward - backward).norm();
  const double speed_change = (end.velocity - start.velocity).norm();
  const double distance_gate = o.join_distance + o.join_distance_per_frame * gap;
  if (distance > distance_gate) return std::nullopt;
  if (speed_change > o.join_max_speed_change) return std::nullopt;
  return speed_change / o.join_max_speed_change + distance / distance_gate;
}

std::vector<TrackPoint> FillGap(const TrackletEnd& end, const TrackletEnd& start, double fps) {
  std::vector<TrackPoint> filled;
  const double span = (start.frame - end.frame) / fps;  // seconds
  for (long long f = end.frame + 1; f < start.frame; ++f) {
    const double s = (f - end.frame) / fps / span;  // 0..1
    const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
    const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
    const double d00 = 6 * s * s - 6 * s, d10 = 3 * s * s - 4 * s + 1;
    const double d01 = -6 * s * s + 6 * s, d11 = 3 * s * s - 2 * s;
    TrackPoint p;
    p.frame = frame_t(f);
    p.position = h00 * end.position + h10 * span * end.velocity + h01 * start.position +
                 h11 * span * start.velocity;
    p.velocity = (d00 * end.position + d10 * span * end.velocity + d01 * start.position +
                  d11 * span * start.velocity) /
                 span;
    p.filled = true;
    filled.push_back(p);
  }
  return filled;
}

std::vector<TrackPoint> LinePoints(long long from, const Eigen::Vector3d& a, long long to,
                                   const Eigen::Vector3d& b, const Eigen::Vector3d& velocity) {
  std::vector<TrackPoint> line;
  for (long long f = from + 1; f < to; ++f) {
    const double s = double(f - from) / double(to - from);
    TrackPoint q;
    q.frame = frame_t(f);
    q.position = (1 - s) * a + s * b;
    q.velocity = velocity;
    q.filled = true;
    line.push_back(q);
  }
  return line;
}

const Candidate* NearestCandidate(const std::vector<Candidate>& candidates,
                                  const Eigen::Vector3d& p, const Eigen::Vector3d& q, double gate) {
  const Candidate* best = nullptr;
  for (const Candidate& c : candidates) {
    const double d = std::min((c.position_in_world - p).norm(), (c.position_in_world - q).norm());
    if (d <= gate) gate = d, best = &c;
  }
  return best;
}

std::vector<TrackPoint> HeldPoints(long long from, long long to, const Eigen::Vector3d& position) {
  std::vector<TrackPoint> held;
  for (long long f = from; f < to; ++f) {
    TrackPoint p;
    p.frame = frame_t(f);
    p.position = position;
    p.filled = true;
    held.push_back(p);
  }
  return held;
}

TrackPoint RawPoint(frame_t frame, const Candidate& c) {
  TrackPoint p;
  p.frame = frame;
  p.position = c.position_in_world;
  p.n_points = c.n_points;
  p.weak_points = c.weak_points;
  p.extent = c.extent.maxCoeff();
  return p;
}

std::vector<TrackletLinker::Active> TrackletLinker::Push(frame_t frame,
                                                         const std::vector<Candidate>& cands) {
  const int n_tracklets = static_cast<int>(active_.size());
  const int n_cands = static_cast<int>(cands.size());
  const double kInf = std::numeric_limits<double>::infinity();
  // Who wants what. Brute force over tracklets x candidates: at <= ~100 birds this is ~10^4
  // distances a frame (microseconds), less than building a k-d tree would cost.
  std::vector<int> taken_by(n_cands, -1);  // tracklet index, or -1
  std::vector<int> wanted(n_cands, 0);     // velocity tracklets wanting the candidate
  std::vector<std::vector<int>> wants(n_tracklets);
  const int half = SmoothingHalfWidth(options_.smoothing_sigma);
  for (int i = 0; i < n_tracklets; ++i) {
    const auto& pts = active_[i].points;
    if (pts.size() < 2) continue;
    // The smoothed last point from the last half+1 points (what SmoothTracklet gives there).
    std::vector<TrackPoint> tail(pts.end() - std::min<std::size_t>(pts.size(), half + 1),
                                 pts.end());
    Eigen::Vector3d x, v;
    FitAt(tail, static_cast<int>(tail.size()) - 1, half, options_.smoothing_sigma, options_.fps, &x,
          &v);
    const Eigen::Vector3d predicted = x + v / options_.fps;
    for (int j = 0; j < n_cands; ++j) {
      if ((cands[j].position_in_world - predicted).norm() <= options_.link_distance) {
        wants[i].push_back(j);
        ++wanted[j];
      }
    }
  }
  std::vector<bool> continues(n_tracklets, false);
  for (int i = 0; i < n_tracklets; ++i) {
    if (wants[i].size() == 1 && wanted[wants[i][0]] == 1) {
      continues[i] = true;
      taken_by[wants[i][0]] = i;
    }
  }
  // One-point tracklets: Hungarian on distance over candidates nobody wanted.
  std::vector<int> newborn, free_cands;
  for (int i = 0; i < n_tracklets; ++i) {
    if (active_[i].points.size() == 1) newborn.push_back(i);
  }
  for (int j = 0; j < n_cands; ++j) {
    if (wanted[j] == 0) free_cands.push_back(j);
  }
  if (!newborn.empty() && !free_cands.empty()) {
    Eigen::MatrixXd cost(newborn.size(), free_cands.size());
    for (std::size_t a = 0; a < newborn.size(); ++a) {
      for (std::size_t b = 0; b < free_cands.size(); ++b) {
        const double d =
            (cands[free_cands[b]].position_in_world - active_[newborn[a]].points.back().position)
                .norm();
        cost(a, b) = d <= options_.first_link_distance ? d : kInf;
      }
    }
    const std::vector<int> match = MaxCardinalityMinCostAssignment(cost);
    for (std::size_t a = 0; a < newborn.size(); ++a) {
      if (match[a] < 0) continue;
      continues[newborn[a]] = true;
      taken_by[free_cands[match[a]]] = newborn[a];
    }
  }
  std::vector<Active> ended, next;
  for (int j = 0; j < n_cands; ++j) {
    if (taken_by[j] >= 0) active_[taken_by[j]].points.push_back(RawPoint(frame, cands[j]));
  }
  for (int i = 0; i < n_tracklets; ++i) {
    (continues[i] ? next : ended).push_back(std::move(active_[i]));
  }
  for (int j = 0; j < n_cands; ++j) {
    if (taken_by[j] >= 0) continue;
    Active a;
    a.serial = next_serial_++;
    a.points.push_back(RawPoint(frame, cands[j]));
    next.push_back(std::move(a));
  }
  active_ = std::move(next);
  return ended;
}

std::vector<TrackletLinker::Active> TrackletLinker::Flush() {
  std::vector<Active> ended = std::move(active_);
  active_.clear();
  return ended;
}

void CheckCandidateFrame(const CandidateFrame& frame, long long previous) {
  if (previous >= 0 && frame.frame.value() <= previous) {
    ThrowInput("frame {} comes after frame {}: frames must be in increasing order",
               frame.frame.value(), previous);
  }
  for (const Candidate& c : frame.candidates) {
    if (!c.position_in_world.allFinite()) {
      ThrowInput("frame {}: a candidate's position is not finite", frame.frame.value());
    }
  }
}

}  // namespace aviary::track_internal
