#include "aviary/track/oracle.h"

#include <algorithm>
#include <limits>

#include "aviary/track/tracklets.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

track_internal::TrackletEnd EndOf(const std::vector<TrackPoint>& p, bool last) {
  const TrackPoint& q = last ? p.back() : p.front();
  return {q.frame.value(), q.position, q.velocity};
}

}  // namespace

OracleForest OracleForest::Build(const std::vector<CandidateFrame>& frames,
                                 const TrackerOptions& options) {
  options.Check();
  track_internal::TrackletLinker linker(options);
  std::vector<track_internal::TrackletLinker::Active> all;
  long long previous = -1;
  for (const CandidateFrame& f : frames) {
    track_internal::CheckCandidateFrame(f, previous);
    while (previous >= 0 && previous + 1 < f.frame.value()) {
      ++previous;
      for (auto& a : linker.Push(frame_t(previous), {})) all.push_back(std::move(a));
    }
    previous = f.frame.value();
    for (auto& a : linker.Push(f.frame, f.candidates)) all.push_back(std::move(a));
  }
  for (auto& a : linker.Flush()) all.push_back(std::move(a));
  std::erase_if(all, [&](const auto& a) {
    return static_cast<int>(a.points.size()) < options.min_tracklet_points;
  });
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
    return std::pair(a.points.front().frame, a.serial) <
           std::pair(b.points.front().frame, b.serial);
  });
  OracleForest forest;
  for (auto& a : all) {
    track_internal::SmoothTracklet(a.points, options.smoothing_sigma, options.fps);
    forest.tracklets_.push_back({std::move(a.points), {}});
  }
  // Every allowed join; starts are sorted by frame, so only a window of them is examined.
  auto& t = forest.tracklets_;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto end = EndOf(t[i].points, true);
    const auto first = std::lower_bound(
        t.begin(), t.end(), end.frame + 1,
        [](const Node& n, long long f) { return n.points.front().frame.value() < f; });
    for (auto it = first;
         it != t.end() && it->points.front().frame.value() <= end.frame + 1 + options.max_gap;
         ++it) {
      if (track_internal::JoinCost(end, EndOf(it->points, false), options)) {
        t[i].next.push_back(static_cast<int>(it - t.begin()));
      }
    }
  }
  // The tracker's start rule (TrackerOptions::extend_start), in its simplest form: a tracklet
  // beginning within extend_start frames of the first frame is held at its first position
  // back to it (after the joins, which read the tracklet's own start).
  if (!frames.empty() && options.extend_start > 0) {
    const long long first = frames.front().frame.value();
    for (Node& n : t) {
      const long long f0 = n.points.front().frame.value();
      if (f0 == first || f0 - first > options.extend_start) continue;
      const auto held = track_internal::HeldPoints(first, f0, n.points.front().position);
      n.points.insert(n.points.begin(), held.begin(), held.end());
    }
  }
  return forest;
}

std::size_t OracleForest::joins() const {
  std::size_t n = 0;
  for (const Node& node : tracklets_) n += node.next.size();
  return n;
}

std::vector<Eigen::Vector3d> OracleForest::Leaves(frame_t start_frame,
                                                  const Eigen::Vector3d& start_point,
                                                  frame_t end_frame) const {
  std::vector<Eigen::Vector3d> leaves;
  if (end_frame < start_frame) return leaves;
  const auto at = [](const Node& n, frame_t f) -> const TrackPoint* {
    if (f < n.points.front().frame || f > n.points.back().frame) return nullptr;
    return &n.points[f.value() - n.points.front().frame.value()];
  };
  int root = -1;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < tracklets_.size(); ++i) {
    if (const TrackPoint* p = at(tracklets_[i], start_frame)) {
      const double d = (p->position - start_point).norm();
      if (d < best) {
        best = d;
        root = static_cast<int>(i);
      }
    }
  }
  if (root < 0) return leaves;
  std::vector<bool> seen(tracklets_.size(), false);
  std::vector<int> stack{root};
  seen[root] = true;
  while (!stack.empty()) {
    const Node& n = tracklets_[stack.back()];
    stack.pop_back();
    if (const TrackPoint* p = at(n, end_frame)) {
      leaves.push_back(p->position);
      continue;
    }
    bool continues = false;
    for (int next : n.next) {
      if (tracklets_[next].points.front().frame > end_frame) continue;
      continues = true;
      if (!seen[next]) {
        seen[next] = true;
        stack.push_back(next);
      }
    }
    if (!continues) leaves.push_back(n.points.back().position);
  }
  return leaves;
}

}  // namespace aviary
