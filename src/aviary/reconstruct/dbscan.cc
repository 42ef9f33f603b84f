#include "aviary/reconstruct/dbscan.h"

#include <cmath>
#include <utility>

#include <nanoflann.hpp>

#include "aviary/util/error.h"

namespace aviary {
namespace {

struct CloudAdaptor {
  const std::vector<Eigen::Vector3f>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<float, CloudAdaptor, float>, CloudAdaptor, 3, unsigned>;

float SquaredDistance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return (a - b).squaredNorm();
}

// The shared expansion: `neighbours(i, out)` fills the eps-neighbourhood of point i.
template <typename Neighbours>
std::vector<int> Expand(std::size_t n, int min_samples, Neighbours&& neighbours) {
  std::vector<int> labels(n, -1);
  std::vector<char> core(n, 0);
  std::vector<std::vector<unsigned>> hoods(n);
  for (std::size_t i = 0; i < n; ++i) {
    neighbours(i, &hoods[i]);
    core[i] = static_cast<int>(hoods[i].size()) >= min_samples;
  }
  int next = 0;
  std::vector<unsigned> stack;
  for (std::size_t i = 0; i < n; ++i) {
    if (!core[i] || labels[i] >= 0) continue;
    const int label = next++;
    labels[i] = label;
    stack.assign(1, static_cast<unsigned>(i));
    while (!stack.empty()) {
      const unsigned p = stack.back();
      stack.pop_back();
      for (unsigned q : hoods[p]) {
        if (labels[q] >= 0) continue;
        labels[q] = label;
        if (core[q]) stack.push_back(q);
      }
    }
  }
  return labels;
}

}  // namespace

void DbscanOptions::Check() const {
  if (!(eps > 0) || !std::isfinite(eps)) ThrowInput("DBSCAN eps is {}; expected > 0", eps);
  if (min_samples < 1) ThrowInput("DBSCAN min_samples is {}; expected >= 1", min_samples);
}

std::vector<int> Dbscan(const std::vector<Eigen::Vector3f>& points, const DbscanOptions& options) {
  options.Check();
  if (points.empty()) return {};
  const CloudAdaptor cloud{&points};
  KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  const float eps2 = static_cast<float>(options.eps * options.eps);
  // nanoflann's radius test is strict (d^2 < r^2); search slightly wider, then keep d <= eps
  // exactly as scikit-learn does.
  const float search2 = std::nextafter(eps2, 2 * eps2);
  std::vector<std::pair<unsigned, float>> found;
  nanoflann::SearchParams params(32, 0, /*sorted=*/false);
  return Expand(points.size(), options.min_samples, [&](std::size_t i, std::vector<unsigned>* out) {
    found.clear();
    tree.radiusSearch(points[i].data(), search2, found, params);
    out->clear();
    for (const auto& [j, d2] : found) {
      if (SquaredDistance(points[i], points[j]) <= eps2) out->push_back(j);
    }
  });
}

std::vector<int> DbscanBruteForce(const std::vector<Eigen::Vector3f>& points,
                                  const DbscanOptions& options) {
  options.Check();
  const float eps2 = static_cast<float>(options.eps * options.eps);
  // Independent of Expand(): cores first, then clusters as connected components of cores
  // numbered by their lowest index, then borders to the lowest-numbered cluster in reach.
  const std::size_t n = points.size();
  std::vector<char> core(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    int count = 0;
    for (std::size_t j = 0; j < n; ++j) count += SquaredDistance(points[i], points[j]) <= eps2;
    core[i] = count >= options.min_samples;
  }
  std::vector<int> labels(n, -1);
  int next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!core[i] || labels[i] >= 0) continue;
    labels[i] = next;
    bool grew = true;
    while (grew) {  // fixed point: every core within eps of a labelled core joins
      grew = false;
      for (std::size_t a = 0; a < n; ++a) {
        if (labels[a] != next || !core[a]) continue;
        for (std::size_t b = 0; b < n; ++b) {
          if (core[b] && labels[b] < 0 && SquaredDistance(points[a], points[b]) <= eps2) {
            labels[b] = next;
            grew = true;
          }
        }
      }
    }
    ++next;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (core[i]) continue;
    int best = -1;
    for (std::size_t j = 0; j < n; ++j) {
      if (core[j] && SquaredDistance(points[i], points[j]) <= eps2 &&
          (best < 0 || labels[j] < best)) {
        best = labels[j];
      }
    }
    labels[i] = best;
  }
  return labels;
}

}  // namespace aviary
