// Internal to the reconstruct module: the two methods behind MakeReconstructor, and the
// pieces of the pointcloud method that tests reach separately.
#pragma once

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "aviary/reconstruct/reconstructor.h"

namespace aviary::reconstruct_internal {

// `cameras[v]` is the rig camera of detection view v (copied).
std::unique_ptr<Reconstructor> MakePointcloud(std::vector<Camera> cameras,
                                              const ReconstructOptions& options);
std::unique_ptr<Reconstructor> MakeStereo(std::vector<Camera> cameras,
                                          const ReconstructOptions& options);

// Linear two-view triangulation from world rays: the DLT equations of both views with
// X_4 = 1, solved by least squares (3x3 normal equations). With exact rays it gives the DLT
// point; nanoseconds instead of the SVD's microseconds, for the ~10^5 pairs of a frame.
bool TriangulateRays(const Camera& a, const Eigen::Vector3d& ray_a, const Camera& b,
                     const Eigen::Vector3d& ray_b, Eigen::Vector3d* point);

// Points hashed into cubic cells of side `radius`, for "is there a point within radius?"
// (27 cells looked at, the first hit ends the search). Hand-written: it answers the ghost
// filter's existence query several times faster than a k-d tree's nearest-neighbour search,
// and needs no tree per frame.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector3f>& points, double radius);
  bool AnyWithin(const Eigen::Vector3f& point) const;

 private:
  static std::uint64_t Key(long x, long y, long z);
  std::vector<Eigen::Vector3f> points_;  // sorted by cell
  std::vector<std::pair<std::uint64_t, std::pair<int, int>>> cells_;  // key -> [begin, end)
  float radius_, radius2_;
};

// The temporal ghost filter: keep[i] is whether points[i] has a point of `previous` or of
// `next` (either may be null: no such frame) within the grids' radius.
std::vector<char> GhostFilter(const std::vector<Eigen::Vector3f>& points, const PointGrid* previous,
                              const PointGrid* next);

// Candidates from a labelled cloud: one per cluster, in label order (median centre per axis,
// point count, axis-aligned extent of the central 90% of the points: 5th to 95th percentile).
std::vector<Candidate> CandidatesFromClusters(const std::vector<Eigen::Vector3f>& points,
                                              const std::vector<int>& labels);

}  // namespace aviary::reconstruct_internal
