// Inside the tracking stage: LPT tracklet linking frame by frame, the Gaussian smoothing of a
// tracklet, and the re-tracking join test between a tracklet end and a later start. Shared by
// the Tracker (track.h) and the oracle (oracle.h); not part of the stage's public API.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "aviary/reconstruct/candidates.h"
#include "aviary/track/track.h"

namespace aviary::track_internal {

// Local linear fit with Gaussian weights (sigma in frames, window +-floor(3 sigma) points,
// cut at the ends of the tracklet) at every point: the smoothed position is the fit's value
// there, the velocity its slope times fps. Hand-written: a 1D Gaussian filter with this edge
// behaviour (unbiased at the ends, where re-tracking reads the velocity) is a few lines, and
// cv::GaussianBlur pads borders instead. A single point keeps velocity zero.
void SmoothTracklet(std::vector<TrackPoint>& points, double sigma, double fps);

// Points of the smoothing window on either side: floor(3 sigma).
int SmoothingHalfWidth(double sigma);

// A tracklet end or start as re-tracking sees it: frame, smoothed position and velocity.
struct TrackletEnd {
  long long frame = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
};

// Whether the end of one tracklet (`end`) may join the start of a later one (`start`): the
// gap is 0..max_gap frames, the projections to the gap's middle meet within the distance
// gate, and the velocities differ by at most join_max_speed_change. Returns the join's cost:
// speed change / join_max_speed_change + projection distance / distance gate, each in 0..1
// (velocity similarity decides between rivals in flight; for perched birds, whose
// velocities are all near zero, the distance does).
std::optional<double> JoinCost(const TrackletEnd& end, const TrackletEnd& start,
                               const TrackerOptions& options);

// Positions and velocities on frames end.frame+1 .. start.frame-1 by cubic Hermite
// interpolation between the two ends (positions and velocities match at both), filled = true.
std::vector<TrackPoint> FillGap(const TrackletEnd& end, const TrackletEnd& start, double fps);

// Points on frames from .. to-1 held at `position`, at rest, filled = true (the start rule,
// TrackerOptions::extend_start, before a track's earliest candidate).
std::vector<TrackPoint> HeldPoints(long long from, long long to, const Eigen::Vector3d& position);

// Points on frames from+1 .. to-1 on the straight line from `a` (at frame `from`) to `b` (at
// frame `to`), all with `velocity`, filled = true (the start and end rules, rests).
std::vector<TrackPoint> LinePoints(long long from, const Eigen::Vector3d& a, long long to,
                                   const Eigen::Vector3d& b, const Eigen::Vector3d& velocity);

// The candidate nearest either of two predictions (a candidate is as near as the nearer of the
// two), if within `gate` metres; nullptr otherwise. Ties: the last one in list order.
const Candidate* NearestCandidate(const std::vector<Candidate>& candidates,
                                  const Eigen::Vector3d& p, const Eigen::Vector3d& q, double gate);

// LPT (paper, "Tracking"; DESIGN §4 track), frame by frame. A tracklet of two points or more
// predicts p = x + v dt from its smoothed last point; each candidate within link_distance of a
// prediction is wanted by that tracklet. A tracklet wanting exactly one candidate that no other
// tracklet wants takes it; a tracklet wanting several, or wanting one another also wants, ends
// there, and those candidates start new tracklets (conservative). A one-point tracklet links by
// Hungarian assignment on distance (first_link_distance) to candidates nobody took. A tracklet
// with no candidate ends.
struct ActiveTracklet {
  long serial = 0;                 // in order of creation
  std::vector<TrackPoint> points;  // raw (unsmoothed) points, consecutive frames
};

class TrackletLinker {
 public:
  using Active = ActiveTracklet;
  explicit TrackletLinker(const TrackerOptions& options) : options_(options) {}

  // Links frame `frame` (the one after the previous call's). Returns the tracklets that ended
  // (their last point is on an earlier frame), raw, in serial order.
  std::vector<Active> Push(frame_t frame, const std::vector<Candidate>& candidates);
  // Ends every active tracklet.
  std::vector<Active> Flush();
  const std::vector<Active>& active() const { return active_; }

 private:
  TrackerOptions options_;
  std::vector<Active> active_;  // in serial order
  long next_serial_ = 0;
};

// A candidate as a raw tracklet point.
TrackPoint RawPoint(frame_t frame, const Candidate& candidate);

// InputError unless `frame` comes after `previous` (-1: the first frame) and every candidate's
// position is finite: the checks of every input of the trackers.
void CheckCandidateFrame(const CandidateFrame& frame, long long previous);

}  // namespace aviary::track_internal
