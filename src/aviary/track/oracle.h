// Oracle mode of the tracker (DESIGN §4 track): instead of choosing one join per tracklet end,
// keep every join the re-tracking gates allow, so that each target's future is a tree of
// tracklets. A WILD sequence counts as solved by the oracle if any leaf of the tree rooted at
// the target's start lands within the threshold of its true end: the figure says how much the
// ambiguities cost, against the one-choice tracker's.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "aviary/reconstruct/candidates.h"
#include "aviary/track/track.h"

namespace aviary {

class OracleForest {
 public:
  // LPT tracklets of `frames` (increasing frame order) with every allowed join between them;
  // tracklets beginning within options.extend_start frames of the first frame are held at
  // their first position back to it (the tracker follows candidates back there as well).
  // InputError for bad options or frames out of order (as TrackCandidates).
  static OracleForest Build(const std::vector<CandidateFrame>& frames,
                            const TrackerOptions& options);

  // Every position at end_frame reachable from the tracklet nearest `start_point` among those
  // with a point at start_frame, following joins forward: a reachable tracklet with a point at
  // end_frame gives that point; one that ends earlier and has no join starting by end_frame
  // gives its last point. Each tracklet gives at most one leaf; empty when no tracklet has a
  // point at start_frame or end_frame < start_frame.
  std::vector<Eigen::Vector3d> Leaves(frame_t start_frame, const Eigen::Vector3d& start_point,
                                      frame_t end_frame) const;

  std::size_t tracklets() const { return tracklets_.size(); }
  std::size_t joins() const;

 private:
  struct Node {
    std::vector<TrackPoint> points;  // smoothed
    std::vector<int> next;           // tracklets this one may join, by start frame
  };
  std::vector<Node> tracklets_;  // by first frame, then serial
};

}  // namespace aviary
