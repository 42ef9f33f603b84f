#include "aviary/track/departures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "aviary/track/tracklets.h"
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

void RestOptions::Check() const {
  const auto frames = [](int value, const char* flag) {
    if (value < 0 || value > 100000) {
      ThrowInput("{} must be in [0, 100000] frames (got {})", flag, value);
    }
  };
  frames(max_gap, "--rest-gap");
  frames(flight_gap, "--flight-gap");
  frames(stopover_gap, "--stopover-gap");
  const auto check = [](double value, const char* flag, double lo, double hi, const char* unit) {
    if (!std::isfinite(value) || value < lo || value > hi) {
      ThrowInput("{} must be in [{}, {}] {} (got {})", flag, lo, hi, unit, value);
    }
  };
  check(distance, "--rest-distance", 0, 5, "metres");
  check(flight_lateral, "--flight-lateral", 0, 5, "metres");
  check(flight_speed, "--flight-speed", 0, 50, "m/s");
  // A flying end's line of flight is its velocity's direction: there is none at rest.
  if (!(flight_speed > 0)) ThrowInput("--flight-speed must be > 0 m/s (got {})", flight_speed);
  check(still_share, "--still-share", 0, 1, "");
  check(flight_reach, "--flight-reach", 0, 100, "");
  if (flight_gap > 0 && !(still_share < 1)) {
    ThrowInput("--still-share must be below 1 (got {}): a still end slower than the flying one",
               still_share);
  }
}

void TwinOptions::Check() const {
  if (!std::isfinite(distance) || distance < 0 || distance > 5) {
    ThrowInput("--twin-distance must be in [0, 5] metres (got {})", distance);
  }
  if (frames < 1 || frames > 100000) {
    ThrowInput("--twin-frames must be in [1, 100000] (got {})", frames);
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

// The tracker's id order: first frame, then first position; ids 0, 1, ...
void Renumber(std::vector<Track>* tracks) {
  std::sort(tracks->begin(), tracks->end(), [](const Track& a, const Track& b) {
    const auto& p = a.points.front().position;
    const auto& q = b.points.front().position;
    return std::make_tuple(a.first_frame().value(), p.x(), p.y(), p.z(), a.id.value()) <
           std::make_tuple(b.first_frame().value(), q.x(), q.y(), q.z(), b.id.value());
  });
  for (std::size_t i = 0; i < tracks->size(); ++i) (*tracks)[i].id = track_t(static_cast<long>(i));
}

// `a` from the first frame (at or after `b0`) where `bird` is more than `radius` from it: what
// stays on the perch once the bird has left.
Track GhostPart(const Track& a, const Track& bird, long b0, double radius, track_t id) {
  Track ghost;
  ghost.id = id;
  bool apart = false;
  for (const TrackPoint& p : a.points) {
    if (p.frame.value() < b0) continue;
    const TrackPoint* q = PointAt(bird, p.frame.value());
    apart = apart || q == nullptr || (q->position - p.position).norm() > radius;
    if (apart) ghost.points.push_back(p);
  }
  return ghost;
}

}  // namespace

std::vector<Track> SpliceDepartures(std::vector<Track> tracks, int min_track_frames,
                                    const DepartureOptions& options) {
  options.Check();
  if (options.radius <= 0) return tracks;
  std::sort(tracks.begin(), tracks.end(),
            [](const Track& a, const Track& b) { return a.id < b.id; });
  const std::size_t n = tracks.size();
  // A ghost (what stays after a departure) is never the bird of another one; the bird of a
  // departure may be the A of a later one (it landed, and took off again).
  std::vector<bool> ghost(n, false);
  const auto drop_short = [&](Track& t) {
    if (static_cast<int>(t.points.size()) < min_track_frames) t.points.clear();
  };
  // Departures one at a time, the earliest take-off first (then the lowest ids): each turns
  // one track that was not a ghost into the ghost, so at most n of them.
  while (true) {
    std::size_t best_a = n, best_b = n;
    for (std::size_t j = 0; j < n; ++j) {
      if (ghost[j] || tracks[j].points.empty()) continue;
      for (std::size_t i = 0; i < n; ++i) {
        if (i == j || tracks[i].points.empty() || !Departs(tracks[i], tracks[j], options)) continue;
        if (best_b == n || tracks[j].first_frame() < tracks[best_b].first_frame() ||
            (tracks[j].first_frame() == tracks[best_b].first_frame() &&
             std::tie(tracks[i].id, tracks[j].id) < std::tie(tracks[best_a].id, tracks[best_b].id))) {
          best_a = i;
          best_b = j;
        }
      }
    }
    if (best_b == n) break;
    const Track b = std::move(tracks[best_b]);
    Track& a = tracks[best_a];
    const long b0 = b.first_frame().value();
    Track bird;
    bird.id = a.id;
    for (const TrackPoint& p : a.points) {
      if (p.frame.value() < b0) bird.points.push_back(p);
    }
    bird.points.insert(bird.points.end(), b.points.begin(), b.points.end());
    // Every other track that starts with B (both followed back to a sequence's first frame)
    // and that B departs from the same way sat on the same perch: a second candidate there
    // (the bird's cloud and the revealed background, or two masks of one view). It too is a
    // ghost from where the bird is away from it. (One that started before B holds a bird
    // before the take-off, perhaps a neighbour's: left alone.)
    for (std::size_t k = 0; k < n; ++k) {
      if (k == best_a || k == best_b || tracks[k].points.empty() ||
          tracks[k].first_frame().value() != b0 || !Departs(tracks[k], b, options)) {
        continue;
      }
      tracks[k] = GhostPart(tracks[k], bird, b0, options.radius, tracks[k].id);
      ghost[k] = true;
      drop_short(tracks[k]);
    }
    tracks[best_b] = GhostPart(a, bird, b0, options.radius, b.id);
    ghost[best_b] = true;
    drop_short(tracks[best_b]);
    tracks[best_a] = std::move(bird);
  }
  std::vector<Track> out;
  for (Track& t : tracks) {
    if (!t.points.empty()) out.push_back(std::move(t));
  }
  Renumber(&out);
  return out;
}

void EndOptions::Check() const {
  if (extend_end < 0 || extend_end > 100000) {
    ThrowInput("--extend-end must be in [0, 100000] frames (got {})", extend_end);
  }
}

std::vector<Track> ExtendEnds(std::vector<Track> tracks, const std::vector<CandidateFrame>& frames,
                              const TrackerOptions& tracker, const EndOptions& options) {
  options.Check();
  if (options.extend_end == 0 || frames.empty()) return tracks;
  const long first = frames.front().frame.value(), last = frames.back().frame.value();
  AVIARY_CHECK(last - first + 1 == static_cast<long>(frames.size()));
  for (Track& t : tracks) {
    if (t.points.empty()) continue;
    const TrackPoint end = t.points.back();
    const long from = end.frame.value();
    if (from >= last || last - from > options.extend_end || from < first) continue;
    TrackPoint taken = end;
    for (long f = from + 1; f <= last; ++f) {
      const long since = f - taken.frame.value();
      if (since > tracker.max_gap + 1) break;
      const Eigen::Vector3d moved = taken.position + end.velocity * (double(since) / tracker.fps);
      const Candidate* best = track_internal::NearestCandidate(
          frames[f - first].candidates, taken.position, moved,
          tracker.link_distance + tracker.join_distance_per_frame * double(since));
      if (best == nullptr) continue;
      TrackPoint p = track_internal::RawPoint(frame_t(f), *best);
      p.velocity = (p.position - taken.position) * (tracker.fps / double(since));
      const auto line = track_internal::LinePoints(taken.frame.value(), taken.position, f,
                                                   p.position, p.velocity);
      t.points.insert(t.points.end(), line.begin(), line.end());
      t.points.push_back(p);
      taken = p;
    }
  }
  return tracks;
}

namespace {

// RestOptions' stop-over from `end` to `start`, both flying: the end's line of flight ahead
// and the start's behind meet (within flight_lateral) where each can reach in the time
// between; the closest approach's distance over flight_lateral, or nullopt.
std::optional<double> StopoverScore(const TrackPoint& end, const TrackPoint& start, long gap,
                                    double fps, const RestOptions& o) {
  const double seconds = double(gap + 1) / fps;
  const double end_speed = end.velocity.norm(), start_speed = start.velocity.norm();
  const Eigen::Vector3d u = end.velocity / end_speed, w = -start.velocity / start_speed;
  const Eigen::Vector3d r = start.position - end.position;
  // Closest points end + s u and start + t w of the two lines (s, t >= 0: ahead, behind).
  const double b = u.dot(w), denominator = 1 - b * b;
  double s = 0, t = 0;
  if (denominator > 1e-6) {
    s = (r.dot(u) - b * r.dot(w)) / denominator;
    t = (b * r.dot(u) - r.dot(w)) / denominator;
  } else {  // parallel: one straight flight through the gap; meet halfway along it
    s = r.dot(u) / 2;
    t = s;
  }
  const double slack = o.flight_lateral;
  if (s < -slack || t < -slack) return std::nullopt;
  if (s > o.flight_reach * end_speed * seconds + slack ||
      t > o.flight_reach * start_speed * seconds + slack) {
    return std::nullopt;
  }
  const double miss = ((end.position + s * u) - (start.position + t * w)).norm();
  if (miss > o.flight_lateral) return std::nullopt;
  return o.flight_lateral > 0 ? miss / o.flight_lateral : 0.0;
}

// RestOptions' landing, take-off or stop-over from `end` to `start` (`gap` frames between):
// its offset from the line(s) of flight over flight_lateral, in [0, 1]; nullopt when it is
// none of them.
std::optional<double> FlightJoinScore(const TrackPoint& end, const TrackPoint& start, long gap,
                                      double fps, const RestOptions& o) {
  const double end_speed = end.velocity.norm(), start_speed = start.velocity.norm();
  Eigen::Vector3d from, to, velocity;
  const bool flights = gap <= o.flight_gap;
  if (flights && end_speed >= o.flight_speed && start_speed <= o.still_share * end_speed) {
    from = end.position;  // landing
    to = start.position;
    velocity = end.velocity;
  } else if (flights && start_speed >= o.flight_speed &&
             end_speed <= o.still_share * start_speed) {
    from = start.position;  // take-off
    to = end.position;
    velocity = -start.velocity;
  } else if (gap <= o.stopover_gap && end_speed >= o.flight_speed &&
             start_speed >= o.flight_speed) {
    return StopoverScore(end, start, gap, fps, o);
  } else {
    return std::nullopt;
  }
  const double speed = velocity.norm();
  const Eigen::Vector3d direction = velocity / speed;
  const Eigen::Vector3d offset = to - from;
  const double along = offset.dot(direction);
  const double lateral = (offset - along * direction).norm();
  const double reach = o.flight_reach * speed * double(gap + 1) / fps + o.flight_lateral;
  if (along < 0 || along > reach || lateral > o.flight_lateral) return std::nullopt;
  return o.flight_lateral > 0 ? lateral / o.flight_lateral : 0.0;
}

// The score of joining `end` (a track's last point) to `start` (a later track's first
// point) as a rest or a landing or take-off (RestOptions), or nullopt.
std::optional<double> StopJoinScore(const TrackPoint& end, const TrackPoint& start, double fps,
                                    const RestOptions& o) {
  const long gap = start.frame.value() - end.frame.value() - 1;
  if (gap < 1) return std::nullopt;
  const double d = (start.position - end.position).norm();
  if (gap <= o.max_gap && d <= o.distance) return o.distance > 0 ? d / o.distance : 0.0;
  return FlightJoinScore(end, start, gap, fps, o);
}

// The order in which joins are taken: score, gap, then the two tracks' ids.
using JoinKey = std::tuple<double, long, long, long>;
using Join = std::pair<JoinKey, std::pair<long, long>>;  // key, (end's track, start's track)

// The joins taken greedily in key order, each end and each start once: end -> start.
std::map<long, long> TakeGreedily(std::vector<Join> joins) {
  std::sort(joins.begin(), joins.end());
  std::map<long, long> next;
  std::set<long> taken;
  for (const auto& [key, pair] : joins) {
    if (next.count(pair.first) || taken.count(pair.second)) continue;
    next[pair.first] = pair.second;
    taken.insert(pair.second);
  }
  return next;
}

// b's points appended to a, the frames between on the straight line.
void AppendAcrossGap(Track* a, const Track& b, double fps) {
  const TrackPoint end = a->points.back();
  const TrackPoint start = b.points.front();
  const long steps = start.frame.value() - end.frame.value();
  const Eigen::Vector3d velocity = (start.position - end.position) * fps / double(steps);
  const auto line = track_internal::LinePoints(end.frame.value(), end.position,
                                               start.frame.value(), start.position, velocity);
  a->points.insert(a->points.end(), line.begin(), line.end());
  a->points.insert(a->points.end(), b.points.begin(), b.points.end());
}

}  // namespace

bool RestOptions::Active() const { return max_gap > 0 || flight_gap > 0 || stopover_gap > 0; }

int RestOptions::Window() const { return std::max({max_gap, flight_gap, stopover_gap}); }

std::vector<Track> JoinRests(std::vector<Track> tracks, double fps, const RestOptions& options) {
  options.Check();
  if (!options.Active()) return tracks;
  AVIARY_CHECK(fps > 0);
  std::sort(tracks.begin(), tracks.end(),
            [](const Track& a, const Track& b) { return a.id < b.id; });
  const std::size_t n = tracks.size();
  // Every possible join (by index into `tracks`), taken greedily in key order.
  std::vector<Join> joins;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const auto score = StopJoinScore(tracks[i].points.back(), tracks[j].points.front(), fps,
                                       options);
      if (!score) continue;
      const long gap =
          tracks[j].first_frame().value() - tracks[i].last_frame().value() - 1;
      joins.push_back({{*score, gap, tracks[i].id.value(), tracks[j].id.value()},
                       {static_cast<long>(i), static_cast<long>(j)}});
    }
  }
  const std::map<long, long> next = TakeGreedily(std::move(joins));
  std::vector<bool> taken(n, false);
  for (const auto& [i, j] : next) taken[j] = true;
  std::vector<Track> out;
  for (std::size_t i = 0; i < n; ++i) {
    if (taken[i]) continue;
    Track t = std::move(tracks[i]);
    for (auto k = next.find(static_cast<long>(i)); k != next.end(); k = next.find(k->second)) {
      AppendAcrossGap(&t, tracks[k->second], fps);
    }
    out.push_back(std::move(t));
  }
  Renumber(&out);
  return out;
}

RestJoiner::RestJoiner(const RestOptions& options, double fps, long long lag)
    : options_(options), fps_(fps) {
  options_.Check();
  AVIARY_CHECK(fps > 0 && lag >= 0);
  settle_ = lag + 2 * (static_cast<long long>(options_.Window()) + 1);
}

std::vector<Track> RestJoiner::Push(long long now, std::vector<TrackStart> starts,
                                    std::vector<Track> finished) {
  if (!options_.Active()) return finished;
  const bool news = !starts.empty() || !finished.empty();
  Add(std::move(starts), std::move(finished));
  // Nothing new and nothing due: what Step would find is what it found last time.
  if (!news && now < next_due_) return {};
  return Step(now, false);
}

std::vector<Track> RestJoiner::Finish(std::vector<TrackStart> starts,
                                      std::vector<Track> finished) {
  if (!options_.Active()) return finished;
  Add(std::move(starts), std::move(finished));
  std::vector<Track> out = Step(0, true);
  AVIARY_CHECK(nodes_.empty());
  return out;
}

std::vector<Track> RestJoiner::PushFrom(long long now, Tracker& tracker) {
  std::vector<TrackStart> starts = tracker.TakeStarted();
  return Push(now, std::move(starts), tracker.TakeFinished());
}

std::vector<Track> RestJoiner::FinishFrom(Tracker& tracker) {
  std::vector<Track> last = tracker.Finish();
  return Finish(tracker.TakeStarted(), std::move(last));
}

void RestJoiner::Add(std::vector<TrackStart> starts, std::vector<Track> finished) {
  for (TrackStart& s : starts) {
    Node& n = nodes_[s.id.value()];
    n.first = s.first;
    n.started = true;
  }
  for (Track& t : finished) {
    Node& n = nodes_[t.id.value()];
    if (!n.started) {  // a tracker that gave no start for it: its first point is final now
      n.first = t.points.front();
      n.started = true;
    }
    n.track = std::move(t);
  }
}

std::vector<Track> RestJoiner::Step(long long now, bool finishing) {
  const auto settled = [&](long long frame) { return finishing || frame + settle_ < now; };
  // The greedy choice over what is known (as JoinRests over the whole input); the joins of
  // ends old enough that every start and rival they could meet is known are final.
  std::vector<std::pair<long long, long>> starts;  // (first frame, id), open starts
  for (const auto& [j, b] : nodes_) {
    if (b.started && !b.taken) starts.emplace_back(b.first.frame.value(), j);
  }
  std::sort(starts.begin(), starts.end());
  std::vector<Join> joins;
  for (const auto& [i, a] : nodes_) {
    if (!a.track || a.end_decided) continue;
    const TrackPoint& end = a.track->points.back();
    const long long e = end.frame.value();
    for (auto it = std::lower_bound(starts.begin(), starts.end(), std::make_pair(e + 2, 0L));
         it != starts.end() && it->first <= e + 1 + options_.Window(); ++it) {
      const long j = it->second;
      if (j == i) continue;
      if (const auto score = StopJoinScore(end, nodes_.at(j).first, fps_, options_)) {
        joins.push_back({{*score, static_cast<long>(it->first - e - 1), i, j}, {i, j}});
      }
    }
  }
  const std::map<long, long> next = TakeGreedily(std::move(joins));
  for (auto& [i, a] : nodes_) {
    if (!a.track || a.end_decided || !settled(a.track->last_frame().value())) continue;
    a.end_decided = true;
    if (const auto it = next.find(i); it != next.end()) {
      a.next = it->second;
      nodes_.at(it->second).taken = true;
    }
  }
  // Chains whose head no end can still take and whose every end is decided: out.
  std::vector<Track> out;
  for (auto it = nodes_.begin(); it != nodes_.end();) {
    const Node& head = it->second;
    bool complete = head.started && !head.taken && settled(head.first.frame.value() - 2);
    long last = it->first;
    while (complete) {
      const Node& n = last == it->first ? head : nodes_.at(last);
      complete = n.track && n.end_decided;
      if (!complete || n.next < 0) break;
      last = n.next;
    }
    if (!complete) {
      ++it;
      continue;
    }
    Track t = std::move(*it->second.track);
    for (long k = it->second.next; k >= 0;) {
      const auto member = nodes_.find(k);
      AppendAcrossGap(&t, *member->second.track, fps_);
      k = member->second.next;
      nodes_.erase(member);
      ++joined_;
    }
    out.push_back(std::move(t));
    it = nodes_.erase(it);
  }
  // The next frame at which an end settles or a head is confirmed without new input.
  next_due_ = std::numeric_limits<long long>::max();
  for (const auto& [i, n] : nodes_) {
    if (n.track && !n.end_decided) {
      next_due_ = std::min(next_due_, n.track->last_frame().value() + settle_ + 1);
    }
    if (n.started && !n.taken && n.first.frame.value() - 2 + settle_ >= now) {
      next_due_ = std::min(next_due_, n.first.frame.value() - 2 + settle_ + 1);
    }
  }
  return out;
}

std::vector<Track> FollowTwins(std::vector<Track> tracks, const TwinOptions& options) {
  options.Check();
  if (options.distance <= 0 || tracks.empty()) return tracks;
  long range_end = 0;
  for (const Track& t : tracks) range_end = std::max(range_end, t.last_frame().value());
  // Each continuation moves a track's end later, never earlier: the loop ends.
  while (true) {
    std::size_t best_a = tracks.size(), best_b = tracks.size();
    std::tuple<long, double, long, long> best_key;  // end frame, mean distance, ids
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      const Track& a = tracks[i];
      const long end = a.last_frame().value();
      if (end >= range_end || static_cast<long>(a.points.size()) < options.frames) continue;
      for (std::size_t j = 0; j < tracks.size(); ++j) {
        const Track& b = tracks[j];
        if (j == i || b.last_frame().value() <= end) continue;
        double sum = 0;
        bool near = true;
        for (long f = end - options.frames + 1; f <= end && near; ++f) {
          const TrackPoint* p = PointAt(b, f);
          const TrackPoint* q = PointAt(a, f);
          near = p != nullptr && (p->position - q->position).norm() <= options.distance;
          if (near) sum += (p->position - q->position).norm();
        }
        if (!near) continue;
        const auto key = std::make_tuple(end, sum / options.frames, a.id.value(), b.id.value());
        if (best_a == tracks.size() || key < best_key) {
          best_key = key;
          best_a = i;
          best_b = j;
        }
      }
    }
    if (best_a == tracks.size()) break;
    const Track& twin = tracks[best_b];
    Track& a = tracks[best_a];
    const long end = a.last_frame().value();
    const long from = end + 1 - twin.first_frame().value();
    a.points.insert(a.points.end(), twin.points.begin() + from, twin.points.end());
  }
  return tracks;
}

std::vector<Track> ApplySequenceRules(std::vector<Track> tracks,
                                      const std::vector<CandidateFrame>& frames,
                                      const TrackerOptions& tracker,
                                      const DepartureOptions& departures,
                                      const RestOptions& rests, const TwinOptions& twins,
                                      const EndOptions& ends) {
  tracks = SpliceDepartures(std::move(tracks), tracker.min_track_frames, departures);
  tracks = JoinRests(std::move(tracks), tracker.fps, rests);
  tracks = FollowTwins(std::move(tracks), twins);
  return ExtendEnds(std::move(tracks), frames, tracker, ends);
}

}  // namespace aviary
