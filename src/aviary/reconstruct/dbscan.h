// DBSCAN (Ester et al. 1996) on 3D points, on a uniform grid of cells of side eps/sqrt(3)
// (dbscan.cc says how, and why it is written here: no Debian-packaged C++ library offers
// DBSCAN, and a k-d tree's generic radius queries were the bottleneck). The labels are
// scikit-learn's, one by one, so that `bench/dbscan_vs_sklearn.py` can compare them exactly:
// distances in float64 from the float32 coordinates, and its rules:
//  - a point's neighbourhood is every point at distance <= eps, itself included;
//  - a point is a core point when its neighbourhood holds >= min_samples points;
//  - clusters are numbered 0, 1, ... in the order of their lowest-index core point;
//  - a border point (not core, within eps of a core point) joins the cluster that reaches it
//    first, i.e. the lowest-numbered cluster among those of its core neighbours;
//  - every other point is noise (label -1), as is a point with a NaN or infinite coordinate
//    (within eps of nothing, itself included; scikit-learn refuses such input).
// The result depends only on the points and their order, never on threads, timing or earlier
// calls (each thread keeps its buffers between calls, their capacity only).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace aviary {

struct DbscanOptions {
  double eps = 0.02;     // metres
  int min_samples = 10;  // points in a core point's eps-neighbourhood, itself included
  void Check() const;    // InputError for eps <= 0 or not finite, min_samples < 1
};

// Labels per point: cluster index >= 0, or -1 for noise.
std::vector<int> Dbscan(const std::vector<Eigen::Vector3f>& points, const DbscanOptions& options);

// The same rules by brute force, O(n^2), sharing only the distance: the reference for tests.
std::vector<int> DbscanBruteForce(const std::vector<Eigen::Vector3f>& points,
                                  const DbscanOptions& options);

}  // namespace aviary
