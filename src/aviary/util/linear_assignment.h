// The linear assignment problem (pair rows with distinct columns at least total cost), used
// wherever the pipeline matches two sets one-to-one: MOT evaluation, tracklet linking.
// Hand-written because none of our dependencies offers one: OpenCV's only solver
// (cv::EMD's transport simplex) is not an assignment API and cannot forbid pairs, and Eigen,
// TBB and the rest have none. This is the O(n^2 m) shortest-augmenting-path form of the
// Hungarian algorithm with row and column potentials (Kuhn-Munkres; Jonker-Volgenant style).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace aviary {

// Among all ways of pairing min(rows, cols) rows with distinct columns, returns one of least
// total cost: for each row its column, or -1 (only when rows > cols, for the rows left out).
// Every entry of `cost` must be finite (an InternalError otherwise). Where several pairings
// tie, which one is returned is deterministic but unspecified.
std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost);

// As above, but a non-finite entry (+inf or NaN) forbids that pair: returns as many allowed
// pairs as possible and, among pairings of that size, one of least total cost; rows left
// unpaired get -1. This is what py-motmetrics does with scipy's solver (forbidden pairs become
// an edge dearer than any pairing of allowed ones), so CLEAR MOT figures agree with it.
std::vector<int> MaxCardinalityMinCostAssignment(const Eigen::MatrixXd& cost);

}  // namespace aviary
