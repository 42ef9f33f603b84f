// The streaming Tracker: LPT tracklets (tracklets.h) -> re-tracking decided per connected
// component of the join graph as soon as no future tracklet can touch the component -> chains
// of joined tracklets -> tracks with ids in start order.
//
// Why the streaming output equals the batch one: an end at frame e can only join starts in
// e+1 .. e+1+max_gap, and a start's node (its smoothed first point and velocity) is fixed once
// its tracklet has M = max(smoothing window, min_tracklet_points) points. So once every
// tracklet that could still produce a start at or before e+1+max_gap has one, the end's edges
// are final; a component whose ends are all final is solved exactly as the whole graph's
// assignment would solve it (an assignment splits over connected components).
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "aviary/track/track.h"
#include "aviary/track/tracklets.h"
#include "aviary/util/error.h"
#include "aviary/util/linear_assignment.h"

namespace aviary {
namespace track_internal {

struct TrackletRecord {
  long serial = 0;
  long long first_frame = 0;  // of a chain head: after ExtendStart
  long long own_first = -1;   // of a chain head: its first tracklet's first frame
  bool ended = false;
  std::vector<TrackPoint> points;  // smoothed; filled in when the tracklet ends
  bool has_start = false, has_end = false;
  TrackletEnd start, end;
  bool start_decided = false, end_decided = false;
  long pred = -1, succ = -1;                         // joined tracklets, -1: none
  std::vector<std::pair<long, double>> start_edges;  // ends that may join this start, cost
  std::vector<long> end_edges;                       // starts this end may join
  // Chain heads only. The chain's points so far (the tracklets from the head to the cursor,
  // merged as they end, gaps filled; merged records other than the head are released), the
  // cursor (the tracklet being followed), whether the chain is finished, its id (-1: none yet).
  std::vector<TrackPoint> merged;
  TrackletEnd merged_end;
  long cursor = -1;
  bool cursor_merged = false;
  bool chain_finished = false;
  long id = -1;
};

}  // namespace track_internal

namespace {

constexpr long long kNever = std::numeric_limits<long long>::max() / 4;

int StartMaturity(const TrackerOptions& o) {
  return std::max(track_internal::SmoothingHalfWidth(o.smoothing_sigma) + 1, o.min_tracklet_points);
}

// How long (frames) an end may wait, once its joins could be final, before it is decided
// even though its component is still open (see Decide).
long long DecisionHorizon(const TrackerOptions& o) { return 2LL * (o.max_gap + StartMaturity(o)); }

void CheckFinite(double value, const char* flag) {
  if (!std::isfinite(value)) ThrowInput("{} must be a finite number (got {})", flag, value);
}

}  // namespace

void TrackerOptions::Check() const {
  CheckFinite(fps, "--fps");
  if (!(fps > 0 && fps <= 10000)) ThrowInput("--fps must be in (0, 10000] Hz (got {})", fps);
  const std::pair<double, const char*> distances[] = {
      {link_distance, "--link-distance"},
      {first_link_distance, "--first-link-distance"},
      {join_distance, "--join-distance"},
      {join_max_speed_change, "--join-max-speed-change"}};
  for (const auto& [value, flag] : distances) {
    CheckFinite(value, flag);
    if (!(value > 0 && value <= 100)) ThrowInput("{} must be in (0, 100] (got {})", flag, value);
  }
  CheckFinite(join_distance_per_frame, "--join-distance-per-frame");
  if (!(join_distance_per_frame >= 0 && join_distance_per_frame <= 10)) {
    ThrowInput("--join-distance-per-frame must be in [0, 10] metres (got {})",
               join_distance_per_frame);
  }
  CheckFinite(smoothing_sigma, "--smoothing-sigma");
  if (!(smoothing_sigma >= 0.3 && smoothing_sigma <= 50)) {
    ThrowInput("--smoothing-sigma must be in [0.3, 50] frames (got {})", smoothing_sigma);
  }
  if (min_tracklet_points < 1 || min_tracklet_points > 1000) {
    ThrowInput("--min-tracklet-points must be in 1..1000 (got {})", min_tracklet_points);
  }
  if (max_gap < 0 || max_gap > 10000)
    ThrowInput("--max-gap must be in 0..10000 frames (got {})", max_gap);
  if (min_track_frames < 1 || min_track_frames > 1000000) {
    ThrowInput("--min-track-frames must be in 1..1000000 (got {})", min_track_frames);
  }
  if (extend_start < 0 || extend_start > 10000) {
    ThrowInput("--extend-start must be in 0..10000 frames (got {})", extend_start);
  }
  if (!(max_weak_share >= 0 && max_weak_share <= 1)) {
    ThrowInput("--max-weak-share must be in [0, 1] (got {})", max_weak_share);
  }
}

bool IsWeakTrack(const Track& track, double max_weak_share) {
  if (max_weak_share >= 1) return false;
  long points = 0, weak = 0;
  for (const TrackPoint& p : track.points) {
    points += p.n_points;
    weak += p.weak_points;
  }
  return points > 0 && static_cast<double>(weak) > max_weak_share * static_cast<double>(points);
}

const TrackPoint* Track::At(frame_t frame) const {
  if (points.empty() || frame < first_frame() || frame > last_frame()) return nullptr;
  return &points[frame.value() - first_frame().value()];
}

Tracker::Tracker(const TrackerOptions& options)
    : options_(options), linker_(std::make_unique<track_internal::TrackletLinker>(options)) {
  options_.Check();
}

Tracker::~Tracker() = default;

std::size_t Tracker::held_tracklets() const {
  std::size_t active_without_record = 0;
  for (const auto& a : linker_->active()) active_without_record += !records_.count(a.serial);
  return records_.size() + active_without_record;
}

void Tracker::Push(const CandidateFrame& frame) {
  AVIARY_CHECK(!spent_);
  if (frame.frame.value() < 0) ThrowInput("frame {} is negative", frame.frame.value());
  track_internal::CheckCandidateFrame(frame, now_);
  // Skipped frames are frames without candidates; once no tracklet is active more of them
  // change nothing but the clock.
  while (now_ >= 0 && now_ + 1 < frame.frame.value() && !linker_->active().empty()) {
    ++now_;
    AddEnded(linker_->Push(frame_t(now_), {}), false);
  }
  now_ = frame.frame.value();
  if (first_frame_ < 0) first_frame_ = now_;
  if (now_ - first_frame_ < options_.extend_start) start_frames_.push_back(frame);
  AddEnded(linker_->Push(frame.frame, frame.candidates), false);
}

std::vector<Track> Tracker::TakeFinished() { return std::exchange(finished_, {}); }

std::vector<TrackStart> Tracker::TakeStarted() { return std::exchange(started_, {}); }

long long TrackerOutputLag(const TrackerOptions& o) {
  return 2 * DecisionHorizon(o) + o.max_gap + o.min_track_frames + StartMaturity(o) +
         o.extend_start;
}

std::vector<Track> Tracker::Finish() {
  AVIARY_CHECK(!spent_);
  AddEnded(linker_->Flush(), true);
  spent_ = true;
  AVIARY_CHECK(pending_ends_.empty() && pending_starts_.empty() && heads_.empty());
  AVIARY_CHECK(records_.empty());
  return TakeFinished();
}

void Tracker::AddEnded(std::vector<track_internal::ActiveTracklet> ended, bool finishing) {
  using track_internal::TrackletEnd;
  std::vector<long> new_starts;
  for (auto& a : ended) {
    if (static_cast<int>(a.points.size()) < options_.min_tracklet_points) continue;
    auto& slot = records_[a.serial];
    if (!slot) {
      slot = std::make_unique<Record>();
      slot->serial = a.serial;
      slot->first_frame = a.points.front().frame.value();
    }
    Record& r = *slot;
    track_internal::SmoothTracklet(a.points, options_.smoothing_sigma, options_.fps);
    r.points = std::move(a.points);
    r.ended = true;
    if (!r.has_start) {
      r.has_start = true;
      r.start = {r.first_frame, r.points.front().position, r.points.front().velocity};
      new_starts.push_back(r.serial);
    }
    r.has_end = true;
    r.end = {r.points.back().frame.value(), r.points.back().position, r.points.back().velocity};
    pending_ends_.insert(r.serial);
  }
  // Active tracklets that reached maturity: their start node is final now.
  const int maturity = StartMaturity(options_);
  for (const auto& a : linker_->active()) {
    if (static_cast<int>(a.points.size()) < maturity || records_.count(a.serial)) continue;
    auto r = std::make_unique<Record>();
    r->serial = a.serial;
    r->first_frame = a.points.front().frame.value();
    std::vector<TrackPoint> prefix(a.points.begin(), a.points.begin() + maturity);
    track_internal::SmoothTracklet(prefix, options_.smoothing_sigma, options_.fps);
    r->has_start = true;
    r->start = {r->first_frame, prefix.front().position, prefix.front().velocity};
    new_starts.push_back(a.serial);
    records_[a.serial] = std::move(r);
  }
  std::sort(new_starts.begin(), new_starts.end());
  for (long serial : new_starts) AddStartNode(serial);
  Decide(finishing);
  AdvanceChains(finishing);
  AssignIds(finishing);
}

void Tracker::AddStartNode(long serial) {
  Record& b = *records_.at(serial);
  // Ends that may join: ended within max_gap + 1 frames before the start, still undecided
  // (an end decided already had its edges final before this start existed; see above).
  for (long e : pending_ends_) {
    Record& a = *records_.at(e);
    if (const auto cost = track_internal::JoinCost(a.end, b.start, options_)) {
      b.start_edges.emplace_back(e, *cost);
      a.end_edges.push_back(serial);
    }
  }
  pending_starts_.insert(serial);
}

long long Tracker::NewStartBound(bool finishing) const {
  // The earliest frame at which a start node not yet known could lie.
  if (finishing) return kNever;
  long long bound = now_ + 1;
  for (const auto& a : linker_->active()) {
    auto it = records_.find(a.serial);
    if (it == records_.end() || !it->second->has_start) {
      bound = std::min<long long>(bound, a.points.front().frame.value());
    }
  }
  return bound;
}

void Tracker::Decide(bool finishing) {
  const long long bound = NewStartBound(finishing);
  const long long horizon = DecisionHorizon(options_);
  const auto settled = [&](long end_serial, long long lag) {
    return records_.at(end_serial)->end.frame + options_.max_gap + 1 + lag < bound;
  };
  std::set<long> seen_ends, seen_starts;
  struct Component {
    std::vector<long> ends, starts;
    bool closed = true;    // every end settled: solve it and decide everything
    bool overdue = false;  // open, but its oldest end waited past the horizon
  };
  std::vector<Component> todo;
  const auto explore = [&](bool from_end, long serial) {
    Component c;
    std::vector<std::pair<bool, long>> queue{{from_end, serial}};
    (from_end ? seen_ends : seen_starts).insert(serial);
    while (!queue.empty()) {
      const auto [is_end, s] = queue.back();
      queue.pop_back();
      const Record& r = *records_.at(s);
      if (is_end) {
        c.ends.push_back(s);
        c.closed = c.closed && settled(s, 0);
        c.overdue = c.overdue || settled(s, horizon);
        for (long b : r.end_edges) {
          if (pending_starts_.count(b) && seen_starts.insert(b).second)
            queue.emplace_back(false, b);
        }
      } else {
        c.starts.push_back(s);
        for (const auto& [a, cost] : r.start_edges) {
          if (pending_ends_.count(a) && seen_ends.insert(a).second) queue.emplace_back(true, a);
        }
      }
    }
    if (c.closed || c.overdue) {
      std::sort(c.ends.begin(), c.ends.end());
      std::sort(c.starts.begin(), c.starts.end());
      todo.push_back(std::move(c));
    }
  };
  for (long s : pending_starts_) {
    if (!seen_starts.count(s)) explore(false, s);
  }
  for (long e : pending_ends_) {
    if (!seen_ends.count(e)) explore(true, e);
  }
  for (const Component& c : todo) {
    if (c.closed) {
      SolveComponent(c.ends, c.starts, std::numeric_limits<long long>::max());
    } else {
      // A component that keeps growing (dense flocks chain ambiguities end to start) would
      // never close: its ends older than half the horizon are decided now, by the
      // assignment over what is known, so that memory and latency stay bounded. The rule
      // depends on frame numbers only, so batch and streaming still agree.
      SolveComponent(c.ends, c.starts, bound - options_.max_gap - 1 - horizon / 2);
    }
  }
}

void Tracker::SolveComponent(const std::vector<long>& ends, const std::vector<long>& starts,
                             long long decide_before) {
  const int rows = static_cast<int>(ends.size()), cols = static_cast<int>(starts.size());
  std::vector<int> match(rows, -1);
  if (rows > 0 && cols > 0) {
    // Rows: ends; columns: the starts, then one "stays unjoined" column per end costing as
    // much as the dearest join the gates allow, so that two poor joins do not beat one good
    // join and one end left alone.
    const double kInf = std::numeric_limits<double>::infinity();
    const double unjoined = 2;  // JoinCost's largest value: both gates at their limit
    Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(rows, cols + rows, kInf);
    for (int c = 0; c < cols; ++c) {
      for (const auto& [a, edge_cost] : records_.at(starts[c])->start_edges) {
        const auto row = std::lower_bound(ends.begin(), ends.end(), a);
        if (row != ends.end() && *row == a) cost(row - ends.begin(), c) = edge_cost;
      }
    }
    for (int r = 0; r < rows; ++r) cost(r, cols + r) = unjoined;
    match = MaxCardinalityMinCostAssignment(cost);
  }
  std::set<long> taken;
  for (int r = 0; r < rows; ++r) {
    Record& a = *records_.at(ends[r]);
    if (a.end.frame >= decide_before) continue;
    if (match[r] >= 0 && match[r] < cols) {
      a.succ = starts[match[r]];
      records_.at(a.succ)->pred = ends[r];
      taken.insert(a.succ);
    }
    a.end_decided = true;
    pending_ends_.erase(ends[r]);
  }
  for (long s : starts) {
    Record& b = *records_.at(s);
    // A start is decided when joined, or when no undecided end may still join it.
    bool open = false;
    for (const auto& [a, cost] : b.start_edges) open = open || pending_ends_.count(a);
    if (!taken.count(s) && open) continue;
    b.start_decided = true;
    pending_starts_.erase(s);
    if (b.pred < 0) {
      b.cursor = s;
      ExtendStart(b);
      const Eigen::Vector3d first = b.merged.empty() ? b.start.position : b.merged.front().position;
      heads_.emplace(b.first_frame, first.x(), first.y(), first.z(), s);
    }
  }
}

void Tracker::ExtendStart(Record& head) const {
  head.own_first = head.first_frame;
  const long long start = head.first_frame;
  if (start - first_frame_ > options_.extend_start || start == first_frame_) return;
  // Backwards from the start node, candidates taken as (frame, candidate).
  const Eigen::Vector3d velocity = head.start.velocity;  // m/s, held over the extension
  long long anchor_frame = start;
  Eigen::Vector3d anchor = head.start.position;
  std::vector<std::pair<long long, const Candidate*>> taken;
  for (auto it = start_frames_.rbegin(); it != start_frames_.rend(); ++it) {
    const long long f = it->frame.value();
    if (f >= start) continue;
    if (anchor_frame - f - 1 > options_.max_gap) break;
    // Two predictions: at the first velocity, and at rest (a start's one-sided velocity fit
    // is noisy, and a bird taking off was perched just before); a candidate is as near as
    // the nearer of the two.
    const Eigen::Vector3d moving = anchor - velocity * ((anchor_frame - f) / options_.fps);
    const Candidate* best = track_internal::NearestCandidate(
        it->candidates, moving, anchor,
        options_.link_distance + options_.join_distance_per_frame * (anchor_frame - f - 1));
    if (best == nullptr) continue;
    taken.emplace_back(f, best);
    anchor_frame = f;
    anchor = best->position_in_world;
  }
  std::reverse(taken.begin(), taken.end());  // oldest first
  // The points from the first frame to start - 1: held before the earliest candidate taken,
  // the candidates' own positions, straight lines between them and up to the start node.
  const long long seen_from = taken.empty() ? start : taken.front().first;
  std::vector<TrackPoint>& out = head.merged;
  out = track_internal::HeldPoints(first_frame_, seen_from,
                                   taken.empty() ? head.start.position : anchor);
  for (std::size_t i = 0; i < taken.size(); ++i) {
    TrackPoint p = track_internal::RawPoint(frame_t(taken[i].first), *taken[i].second);
    p.velocity = velocity;
    out.push_back(p);
    const bool last = i + 1 == taken.size();
    const long long next_frame = last ? start : taken[i + 1].first;
    const Eigen::Vector3d next =
        last ? head.start.position : taken[i + 1].second->position_in_world;
    const auto line =
        track_internal::LinePoints(taken[i].first, p.position, next_frame, next, velocity);
    out.insert(out.end(), line.begin(), line.end());
  }
  head.first_frame = first_frame_;
}

void Tracker::AdvanceChains(bool) {
  for (const auto& head : heads_) {
    const long head_serial = std::get<4>(head);
    Record& h = *records_.at(head_serial);
    while (!h.chain_finished) {
      Record& c = *records_.at(h.cursor);
      if (!c.ended) break;
      if (!h.cursor_merged) {
        if (h.cursor != head_serial) {
          for (auto& p : track_internal::FillGap(h.merged_end, c.start, options_.fps)) {
            h.merged.push_back(p);
          }
        }
        h.merged.insert(h.merged.end(), c.points.begin(), c.points.end());
        std::vector<TrackPoint>().swap(c.points);
        h.merged_end = c.end;
        h.cursor_merged = true;
      }
      if (!c.end_decided) break;
      const long next = c.succ;
      if (h.cursor != head_serial) records_.erase(h.cursor);
      if (next < 0) {
        h.chain_finished = true;
        break;
      }
      h.cursor = next;
      h.cursor_merged = false;
    }
  }
}

void Tracker::AssignIds(bool finishing) {
  long long bound = NewStartBound(finishing);
  for (long s : pending_starts_) bound = std::min<long long>(bound, records_.at(s)->first_frame);
  // A start not decided yet that lies within extend_start frames of the first frame will
  // begin at the first frame.
  if (bound - first_frame_ <= options_.extend_start) bound = std::min(bound, first_frame_);
  std::vector<long> done;
  for (auto it = heads_.begin(); it != heads_.end();) {
    const long serial = std::get<4>(*it);
    Record& h = *records_.at(serial);
    if (h.id < 0) {
      // Ids go in start order: only once no earlier-starting head can still appear.
      if (h.first_frame >= bound) break;
      const long long last = h.chain_finished               ? h.merged_end.frame
                             : records_.at(h.cursor)->ended ? records_.at(h.cursor)->end.frame
                                                            : now_;
      // What ExtendStart added does not count: it must not turn a short ghost into a track.
      const bool long_enough = last - h.own_first + 1 >= options_.min_track_frames;
      if (!long_enough && !h.chain_finished) break;  // its fate decides later ids
      if (!long_enough) {                            // finished short: dropped
        records_.erase(serial);
        it = heads_.erase(it);
        continue;
      }
      h.id = next_id_++;
      TrackStart start{track_t(h.id), {}};
      if (!h.merged.empty()) {
        start.first = h.merged.front();
      } else {  // the first tracklet still running: its start node is its first point
        start.first.frame = frame_t(h.first_frame);
        start.first.position = h.start.position;
        start.first.velocity = h.start.velocity;
      }
      started_.push_back(start);
    }
    if (h.chain_finished) {
      finished_.push_back(BuildTrack(serial));
      records_.erase(serial);
      it = heads_.erase(it);
      continue;
    }
    ++it;
  }
}

Track Tracker::BuildTrack(long head) const {
  const Record& h = *records_.at(head);
  AVIARY_CHECK(h.chain_finished);
  Track track{track_t(h.id), h.merged};
  for (std::size_t i = 1; i < track.points.size(); ++i) {
    AVIARY_CHECK(track.points[i].frame.value() == track.points[i - 1].frame.value() + 1);
  }
  return track;
}

std::vector<Track> TrackCandidates(const std::vector<CandidateFrame>& frames,
                                   const TrackerOptions& options) {
  Tracker tracker(options);
  std::vector<Track> tracks;
  for (const CandidateFrame& f : frames) {
    tracker.Push(f);
    for (Track& t : tracker.TakeFinished()) tracks.push_back(std::move(t));
  }
  for (Track& t : tracker.Finish()) tracks.push_back(std::move(t));
  std::sort(tracks.begin(), tracks.end(),
            [](const Track& a, const Track& b) { return a.id < b.id; });
  return tracks;
}

std::optional<Eigen::Vector3d> WildEndPoint(const std::vector<Track>& tracks, frame_t start_frame,
                                            const Eigen::Vector3d& start_point, frame_t end_frame) {
  const Track* best = nullptr;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const Track& t : tracks) {
    const TrackPoint* p = t.At(start_frame);
    if (!p) continue;
    const double d = (p->position - start_point).norm();
    if (d < best_distance) {
      best_distance = d;
      best = &t;
    }
  }
  if (!best) return std::nullopt;
  if (const TrackPoint* p = best->At(end_frame)) return p->position;
  return end_frame < best->first_frame() ? best->points.front().position
                                         : best->points.back().position;
}

}  // namespace aviary
