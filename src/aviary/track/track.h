// The tracking stage (DESIGN §4 track, docs/track.md): 3D candidates per frame (reconstruct)
// -> LPT tracklets (prediction + conservative linking) -> re-tracking (tracklets joined across
// short gaps by a global assignment, gaps filled, short tracks dropped) -> 3D tracks.
// Two entry points give identical output: the streaming Tracker (bounded memory, for long
// recordings) and TrackCandidates (a frame range in memory, e.g. one WILD sequence).
//
//   TrackerOptions options;          // options.fps = recording's frame rate
//   Tracker tracker(options);
//   while (reader.Read(&frame)) {
//     tracker.Push(frame);
//     for (Track& t : tracker.TakeFinished()) writer.Write(t);
//   }
//   for (Track& t : tracker.Finish()) writer.Write(t);
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "aviary/reconstruct/candidates.h"
#include "aviary/util/ids.h"

namespace aviary {

// Every threshold of the stage; defaults and the reasons for them in docs/track.md.
struct TrackerOptions {
  double fps = 40.0;  // frame rate of the candidates, Hz (velocities are in m/s)
  // LPT: a candidate links to a tracklet when it lies within link_distance metres of the
  // tracklet's predicted position p = x + v dt (tracklets of two points or more).
  double link_distance = 0.10;
  // LPT: a one-point tracklet (no velocity yet) links by a Hungarian assignment on distance
  // to the candidates no other tracklet took, if within first_link_distance metres.
  double first_link_distance = 0.15;
  // Gaussian smoothing of each tracklet's positions and velocities (a local linear fit with
  // Gaussian weights over +-3 sigma), sigma in frames; also gives the prediction's velocity.
  double smoothing_sigma = 3.0;
  // Tracklets with fewer points are noise (ghosts, ambiguous flickers) and are not re-tracked.
  int min_tracklet_points = 2;
  // Re-tracking: a tracklet end and a later start may join across up to max_gap missing
  // frames when their projections (end forward, start backward, to the gap's middle) lie
  // within join_distance + join_distance_per_frame * gap metres of each other, and their
  // velocities differ by at most join_max_speed_change m/s. Rival joins are settled by one
  // assignment minimizing the sum of speed change / join_max_speed_change + projection
  // distance / distance gate (each in 0..1; an end left unjoined costs 2).
  int max_gap = 20;
  double join_distance = 0.2;
  double join_distance_per_frame = 0.02;
  double join_max_speed_change = 2.0;
  // Tracks spanning fewer frames are dropped (ghost trajectories).
  int min_track_frames = 10;
  // Start of the input: a track whose first tracklet begins within extend_start frames of
  // the first frame given is followed back to that frame. Per earlier frame it takes the
  // candidate nearest to its first point projected back at its first velocity or held at
  // rest, within link_distance + join_distance_per_frame * (frames since the last one
  // taken); frames between are filled, and frames before the earliest taken are held at
  // it. LPT starts a track only once a candidate links unambiguously, which for a perched
  // bird whose cloud jitters, splits or drops out can be a few frames after the input
  // begins; in a closed aviary that bird was there from the first frame (the WILD protocol
  // reads every hypothesis at a sequence's first frame). What this adds does not count
  // towards min_track_frames. 0: off.
  int extend_start = 20;
  // Tracks whose candidates' points are more than this share weak points (pointcloud with
  // --weak-max-vetoes: points that passed only the weak trifocal rule) are not output
  // (IsWeakTrack): a crossing of two birds' rays makes tracks of weak points only, a bird the
  // detector misses in some views makes weak points while it sits and strong ones once the
  // views see it. The tracker itself keeps them (ids included: a dropped track leaves a gap
  // in the ids); the writers of `aviary track` and `aviary run` and the WILD benchmark drop
  // them. 1: keep every track. 0.9: with --weak-max-vetoes 2, MOTA of the
  // 5-minute scene's tracks 0.12 -> 0.45 (0.04 -> 0.37 on a second scene) for one WILD
  // sequence of 81 (docs/track.md).
  double max_weak_share = 0.9;

  // InputError naming the option (in its --flag form) for a non-finite, negative or absurd
  // value.
  void Check() const;
};

struct TrackPoint {
  frame_t frame;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // smoothed, world metres
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // smoothed, m/s
  int n_points = 0;     // of the candidate behind it; 0 for a filled point
  int weak_points = 0;  // of those, weak (Candidate::weak_points)
  double extent = 0;    // largest side of the candidate's extent box, metres; 0 when filled
  bool filled = false;  // interpolated across a gap, no candidate behind it
  bool operator==(const TrackPoint&) const = default;
};

struct Track {
  track_t id;
  std::vector<TrackPoint> points;  // consecutive frames, at least min_track_frames of them
  frame_t first_frame() const { return points.front().frame; }
  frame_t last_frame() const { return points.back().frame; }
  // The point at `frame`, or nullptr outside the track.
  const TrackPoint* At(frame_t frame) const;
  bool operator==(const Track&) const = default;
};

// A kept track's first point, known long before the track ends (Tracker::TakeStarted).
struct TrackStart {
  track_t id;
  TrackPoint first;  // frame, position, velocity as the finished track will have them
};

namespace track_internal {
class TrackletLinker;
struct ActiveTracklet;
struct TrackletRecord;
}  // namespace track_internal

// The streaming tracker. Memory: the active tracklets, the tracklets ended within the last
// max_gap + M frames (M = max(floor(3 sigma) + 1, min_tracklet_points); their joins are
// undecided; at most 3 (max_gap + M) frames where a dense flock keeps a join component open,
// see docs/track.md "Decision horizon"), one record per track still alive holding its points
// so far, finished tracks waiting for an earlier-starting track's id, and the candidates of
// the first extend_start frames; never the whole input. Output: Push() the frames in
// increasing order (skipped frames count as frames without candidates); the tracks of
// TakeFinished() calls and Finish(), put together and sorted by id, equal TrackCandidates()
// on the same frames, however the calls interleave.
// Ids: 0, 1, 2, ... in order of (first frame, first position x, y, z) of the kept tracks.
class Tracker {
 public:
  explicit Tracker(const TrackerOptions& options);  // options.Check() first
  ~Tracker();
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  // InputError when frame.frame is not after the previous one, or a position is not finite.
  void Push(const CandidateFrame& frame);
  // Tracks completed since the last call, in order of completion (not of id).
  std::vector<Track> TakeFinished();
  // Ends every tracklet and returns the remaining tracks; the tracker is then spent.
  std::vector<Track> Finish();
  // The first points of the tracks given ids since the last call, in id order (a track gets
  // its id once it is kept, long before it ends; its first point is final then). Kept until
  // taken: a caller that never takes them holds one point per track.
  std::vector<TrackStart> TakeStarted();

  // Tracklets held now (active + awaiting re-tracking or emission), for the memory bound.
  std::size_t held_tracklets() const;

 private:
  using Record = track_internal::TrackletRecord;
  void AddEnded(std::vector<track_internal::ActiveTracklet> ended, bool finishing);
  void AddStartNode(long serial);
  void Decide(bool finishing);
  void SolveComponent(const std::vector<long>& ends, const std::vector<long>& starts,
                      long long decide_before);
  void AdvanceChains(bool finishing);
  void AssignIds(bool finishing);
  long long NewStartBound(bool finishing) const;
  Track BuildTrack(long head) const;
  void ExtendStart(Record& head) const;

  TrackerOptions options_;
  std::unique_ptr<track_internal::TrackletLinker> linker_;
  std::map<long, std::unique_ptr<Record>> records_;  // by tracklet serial
  std::set<long> pending_ends_, pending_starts_;     // known, undecided
  // Chain heads waiting for an id, in id order: (first frame, x, y, z, serial).
  std::set<std::tuple<long long, double, double, double, long>> heads_;
  std::vector<Track> finished_;
  std::vector<TrackStart> started_;
  long long now_ = -1;          // last frame pushed
  long long first_frame_ = -1;  // first frame pushed
  // The frames pushed within extend_start frames of the first one (what ExtendStart reads).
  std::vector<CandidateFrame> start_frames_;
  long next_id_ = 0;
  bool spent_ = false;
};

// How many frames after a track's first frame the tracker gives out its start (TakeStarted),
// and after its last frame the track (TakeFinished), with these options: its decision horizon
// twice, the gap joined, the frames a track needs to be kept and a start to be final, and the
// start rule's reach. A bound in practice, not a proof (a dense flock's open components could
// exceed it); RestJoiner waits this long, and a start given out later than that is not joined
// to an end decided before it.
long long TrackerOutputLag(const TrackerOptions& options);

// The batch call: every track of `frames` (a frame range in increasing order), sorted by id.
std::vector<Track> TrackCandidates(const std::vector<CandidateFrame>& frames,
                                   const TrackerOptions& options);

// Whether `track` is made mostly of weak points: the weak points of its candidates are more
// than `max_weak_share` of all their points (filled points count for nothing). False when
// max_weak_share >= 1 or the track has no points from candidates.
bool IsWeakTrack(const Track& track, double max_weak_share);

// The WILD protocol on tracks: the track with a point at start_frame nearest `start_point`,
// and its position at end_frame (its last position if it ends before). nullopt when no track
// has a point at start_frame.
std::optional<Eigen::Vector3d> WildEndPoint(const std::vector<Track>& tracks, frame_t start_frame,
                                            const Eigen::Vector3d& start_point, frame_t end_frame);

}  // namespace aviary
