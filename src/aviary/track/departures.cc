#include "aviary/track/departures.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "aviary/util/error.h"

namespace aviary {

void DepartureOptions::Check() const {
  const auto check = [](double value, const char* flag, double max) {
    if (!std::isfinite(value) || value < 0 || value > max) {
      ThrowInput("{} must be in [0, {}] (got {})", flag, max, value);
    }
  };
  check(radius, "--departure-radius", 5);
  check(stay_distance, "--departure-stay-distance", 5);
  check(depart_distance, "--departure-distance", 50);
  if (ghost_frames < 0 || ghost_frames > 100000) {
    ThrowInput("--departure-ghost-frames must be in [0, 100000] (got {})", ghost_frames);
  }
}

namespace {

// The positions of a track are consecutive frames: the point at `frame`, or nullptr.
const TrackPoint* PointAt(const Track& t, long frame) {
  const long i = frame - t.first_frame().value();
  if (i < 0 || i >= static_cast<long>(t.points.size())) return nullptr;
  return &t.points[i];
}

// Does `b` depart from `a` (the rule in the header)? `a` must have a point at b's first frame.
bool Departs(const Track& a, const Track& b, const DepartureOptions& o) {
  const long b0 = b.first_frame().value();
  if (b0 < a.first_frame().value()) return false;
  const TrackPoint* at = PointAt(a, b0);
  if (at == nullptr) return false;
  const Eigen::Vector3d perch = at->position;
  if ((b.points.front().position - perch).norm() > o.radius) return false;
  const long a_end = a.last_frame().value();
  if (a_end - b0 > o.ghost_frames) return false;  // sat on longer than a ghost lasts: a bird
  for (long f = b0; f <= a_end; ++f) {
    if ((PointAt(a, f)->position - perch).norm() > o.stay_distance) return false;
  }
  for (const TrackPoint& p : b.points) {
    if ((p.position - perch).norm() > o.depart_distance) return true;
  }
  return false;
}

}  // namespace

std::vector<Track> SpliceDepartures(std::vector<Track> tracks, int min_track_frames,
                                    const DepartureOptions& options) {
  options.Check();
  if (options.radius <= 0) return tracks;
  std::sort(tracks.begin(), tracks.end(),
            [](const Track& a, const Track& b) { return a.id < b.id; });
  const std::size_t n = tracks.size();
  std::vector<bool> used(n, false);  // a track is A or B of at most one departure
  std::vector<Track> out;
  for (std::size_t i = 0; i < n; ++i) {
    if (used[i]) continue;
    const Track& a = tracks[i];
    // The earliest departure from A (then the lowest id): deterministic.
    std::size_t best = n;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i || used[j] || !Departs(a, tracks[j], options)) continue;
      if (best == n || tracks[j].first_frame() < tracks[best].first_frame()) best = j;
    }
    if (best == n) continue;
    used[i] = used[best] = true;
    Track& b = tracks[best];
    const long b0 = b.first_frame().value();
    Track bird;
    bird.id = a.id;
    for (const TrackPoint& p : a.points) {
      if (p.frame.value() < b0) bird.points.push_back(p);
    }
    bird.points.insert(bird.points.end(), b.points.begin(), b.points.end());
    // The ghost: A from the first frame where the bird is away from it.
    Track ghost;
    ghost.id = b.id;
    bool apart = false;
    for (const TrackPoint& p : a.points) {
      if (p.frame.value() < b0) continue;
      const TrackPoint* q = PointAt(b, p.frame.value());
      apart = apart || q == nullptr || (q->position - p.position).norm() > options.radius;
      if (apart) ghost.points.push_back(p);
    }
    tracks[i] = std::move(bird);
    b.points.clear();  // joined to the bird
    if (static_cast<int>(ghost.points.size()) >= min_track_frames) out.push_back(std::move(ghost));
  }
  for (Track& t : tracks) {
    if (!t.points.empty()) out.push_back(std::move(t));
  }
  // The tracker's id order: first frame, then first position.
  std::sort(out.begin(), out.end(), [](const Track& a, const Track& b) {
    const auto& p = a.points.front().position;
    const auto& q = b.points.front().position;
    return std::make_tuple(a.first_frame().value(), p.x(), p.y(), p.z(), a.id.value()) <
           std::make_tuple(b.first_frame().value(), q.x(), q.y(), q.z(), b.id.value());
  });
  for (std::size_t i = 0; i < out.size(); ++i) out[i].id = track_t(static_cast<long>(i));
  return out;
}

}  // namespace aviary
