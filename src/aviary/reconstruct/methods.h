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

// The aviary box (`volume`) grown by `volume_margin` on every side: both methods keep only the
// points inside it, less those within `surface_margin` of the box's faces (floor, walls,
// ceiling), where shadows lie.
class GrownVolume {
 public:
  explicit GrownVolume(const ReconstructOptions& o)
      : box_lo_(o.volume[0], o.volume[1], o.volume[2]),
        box_hi_(o.volume[3], o.volume[4], o.volume[5]),
        lo_(box_lo_.array() - o.volume_margin),
        hi_(box_hi_.array() + o.volume_margin),
        surface_margin_(o.surface_margin) {}
  bool Contains(const Eigen::Vector3d& x) const {
    if (!(x.array() >= lo_.array()).all() || !(x.array() <= hi_.array()).all()) return false;
    return !(surface_margin_ > 0) || SurfaceDistance(x) >= surface_margin_;
  }
  // Distance from x to the surface of the (ungrown) box, inside or out.
  double SurfaceDistance(const Eigen::Vector3d& x) const {
    const Eigen::Array3d below = box_lo_.array() - x.array();  // > 0: outside, below
    const Eigen::Array3d above = x.array() - box_hi_.array();  // > 0: outside, above
    const Eigen::Array3d outside = below.max(above).max(0.0);
    if ((outside > 0).any()) return outside.matrix().norm();
    return (-below).min(-above).minCoeff();
  }

 private:
  Eigen::Vector3d box_lo_, box_hi_, lo_, hi_;
  double surface_margin_;
};

// The point indices of each cluster label 0..n-1, in point order (-1: noise, in none).
std::vector<std::vector<int>> ClusterMembers(const std::vector<int>& labels);

// Renumbers cluster labels by first appearance, so they are 0..n-1 in a deterministic order.
void RenumberLabels(std::vector<int>* labels);

// Linear two-view triangulation from world rays: the DLT equations of both views with
// X_4 = 1, solved by least squares (3x3 normal equations). With exact rays it gives the DLT
// point; nanoseconds instead of the SVD's microseconds, for the ~10^5 pairs of a frame.
bool TriangulateRays(const Camera& a, const Eigen::Vector3d& ray_a, const Camera& b,
                     const Eigen::Vector3d& ray_b, Eigen::Vector3d* point);

// The order in which std::sort puts the pairs (values[k], k): `order` gets the k, by value,
// equal values by k. A stable least-significant-digit radix sort of the doubles' bits mapped
// to unsigned integers of the same order (-0 as +0; no NaN), 8 bits a pass, passes in which
// every value has the same digit skipped. Written by hand: the azimuth sort of the pair
// matching was 15% of reconstruction's time with std::sort (its comparisons mispredicted),
// and the standard library has no radix sort. `scratch`: working space, reused.
struct SortScratch {
  std::vector<std::uint64_t> keys, other_keys;
  std::vector<int> other_order;
};
void SortedOrder(const std::vector<double>& values, std::vector<int>* order,
                 SortScratch* scratch);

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

// The cut of a cluster in two along its principal axis (the eigenvector of the points'
// covariance with the largest eigenvalue) where the two sides' summed squared distances to
// their own means along that axis are least: two perched birds whose clouds touch, which no
// density threshold separates. Writes 0 or 1 per point and returns true when each side has
// at least `min_points`; otherwise returns false and leaves `parts` unspecified.
bool HalveAlongPrincipalAxis(const std::vector<Eigen::Vector3f>& points, int min_points,
                             std::vector<int>* parts);

// The split of a wide cluster as a partition: `parts` labels `points` (a finer clustering's
// labels, -1 for noise); every point that is noise or in a part of fewer than `min_points`
// points takes the label of the nearest point (ties: the lower index) in a part of at least
// `min_points`. Unchanged when no part is that large. Halving DBSCAN's eps asks for eight
// times the density, which the sparse clouds of birds seen by few views do not have: as
// noise, most points of a row of perched birds were dropped with the fragments, and a bird
// with a thin core lost its candidate (docs/reconstruct.md "The split as a partition").
void AssignToNearestPart(const std::vector<Eigen::Vector3f>& points, int min_points,
                         std::vector<int>* parts);

// The temporal ghost filter: keep[i] is whether points[i] has a point of `previous` or of
// `next` (either may be null: no such frame) within the grids' radius.
std::vector<char> GhostFilter(const std::vector<Eigen::Vector3f>& points, const PointGrid* previous,
                              const PointGrid* next);

// Where a point of the cloud came from: the mask pair (view_a, mask_a), (view_b, mask_b) whose
// pixels it triangulates (indices into the frame's views and their mask lists).
struct PointSource {
  std::uint8_t view_a = 0, view_b = 0;
  std::uint16_t mask_a = 0, mask_b = 0;
  bool weak = false;  // passed only the weak trifocal rule (ReconstructOptions::weak_max_vetoes)
};

struct SourcedCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<PointSource> sources;  // one per point
  void clear() {
    points.clear();
    sources.clear();
  }
};

// The views in which two parts of a cluster (parts[k], 0 or 1, for the point members[k] of
// `sources`) have their points mostly from different masks: each part's most frequent mask
// of the view among its points' two sources (ties: the lower mask), compared where both
// parts have points from the view. The halves of one bird's cloud share its masks in every
// view; two birds side by side are two masks in some view.
int ViewsParted(const std::vector<int>& members, const std::vector<int>& parts,
                const std::vector<PointSource>& sources, int views);

// Candidates from a labelled cloud: one per cluster, in label order (median centre per axis,
// point count, axis-aligned extent of the central 90% of the points: 5th to 95th percentile;
// with `sources`, the weak points counted).
std::vector<Candidate> CandidatesFromClusters(const std::vector<Eigen::Vector3f>& points,
                                              const std::vector<int>& labels,
                                              const std::vector<PointSource>* sources = nullptr);

// Within one camera pair, the points of a mask pair (a, b) of two birds' masks are rays that
// happen to cross (two birds on one epipolar band, confirmed by a third view that sees some
// bird there); the pair of the same bird's masks gives many more, from all its pixels. A
// mask pair is kept when its points are at least `share` of the most that mask a
// shares with any mask of view j, and of the most that b shares with any mask of view i.
void KeepStrongMaskPairs(double share, SourcedCloud* cloud);

// Clusters under `min_points` points are fragments at a cloud's edge: noise. Every function
// below leaves the labels numbered 0..n-1 by first appearance (-1: noise).
void DropSmallClusters(int min_points, std::vector<int>* labels);

// Two birds perched side by side make one cloud, but most views see them as two masks. A
// cluster is split by the masks of one view v when two or more of v's masks each gave it
// `min_points` points, and `agree_views - 1` other views agree: among the
// points of pair (v, w), the parts' most used masks of w are not all the same (a bird that
// v's detector cut in two is one mask in the other views, and stays whole). v is the view
// whose second-largest mask share is largest. Points whose pair did not use one of those
// masks of v join the part with the nearest mean.
void SplitByMasks(const std::vector<Eigen::Vector3f>& points,
                  const std::vector<PointSource>& sources, int views, int min_points,
                  int agree_views, std::vector<int>* labels);

// A bird's cloud cut in pieces (by DBSCAN's density, or by the split of wide clusters) gives
// pieces made of the same masks: two clusters whose means lie within `distance` are one bird
// when every view in which both have points gives both the same most used mask (and there
// is such a view). Two neighbours whose rays cross in a mixed cloud between them differ in
// some view and stay apart. Merged transitively (union-find over the close pairs).
void MergeByMasks(const std::vector<Eigen::Vector3f>& points,
                  const std::vector<PointSource>& sources, int views, double distance,
                  std::vector<int>* labels);

// Every mask is one bird (or a few that overlap in that view), so its pixels belong to one
// cluster, the one they gave the most points, or to a few with comparable shares: a cluster
// "owns" a mask when it holds at least `own_share` of the points of the mask's largest
// cluster. Rays of two birds crossing where a third view happens to see a bird, and
// fragments split off a bird's cloud, are made of masks whose own cloud is elsewhere: a
// cluster is kept when it owns a mask in at least `min_own_views` views. (The stereo
// baseline gets such an exclusion by using each mask once.)
void DropUnownedClusters(const std::vector<PointSource>& sources, int min_own_views,
                         double own_share, std::vector<int>* labels);

// A cluster is dropped when a larger one (more points) gives the same most used mask in at
// least `shared_views` of the views in which both have points and a different one in at
// most one of them: the meeting of one bird's rays in those views with another mask's in the
// last (a neighbour's, a false mask's) beside the bird's own cloud, or a piece of the bird's
// cloud that such a mask cut off. Two birds that as many views tell apart as SplitByMasks
// needs (two) are never dropped for each other. Labels renumbered.
void DropCrossings(const std::vector<PointSource>& sources, int views, int shared_views,
                   std::vector<int>* labels);

// Drops every cluster that has points in at least `min_views` views and whose most used mask
// in each of them is the most used mask of some larger cluster (not necessarily the same one):
// several birds' rays, one per view, meeting where no bird is. 0: off. Labels renumbered.
void DropExplained(const std::vector<PointSource>& sources, int views, int min_views,
                   std::vector<int>* labels);

}  // namespace aviary::reconstruct_internal
