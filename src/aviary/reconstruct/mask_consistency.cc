// Mask consistency of the pointcloud method (docs/reconstruct.md, "Masks"): every point
// knows the two masks it triangulates, and a mask is one bird. Hand-written: these rules are
// ours (no library knows what a mask pair is); they only count and compare small integers.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "aviary/reconstruct/methods.h"

namespace aviary::reconstruct_internal {
namespace {

constexpr std::uint32_t MaskKey(int view, int mask) {
  return (static_cast<std::uint32_t>(view) << 16) | static_cast<std::uint32_t>(mask);
}

// (view, mask) -> number of the points of `member` whose pair used that mask, sorted by key.
std::vector<std::pair<std::uint32_t, int>> MaskCounts(const std::vector<PointSource>& sources,
                                                      const std::vector<int>& member) {
  std::vector<std::uint32_t> keys;
  keys.reserve(2 * member.size());
  for (int k : member) {
    keys.push_back(MaskKey(sources[k].view_a, sources[k].mask_a));
    keys.push_back(MaskKey(sources[k].view_b, sources[k].mask_b));
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::pair<std::uint32_t, int>> counts;
  for (std::uint32_t key : keys) {
    if (counts.empty() || counts.back().first != key) counts.emplace_back(key, 0);
    ++counts.back().second;
  }
  return counts;
}

// Per view, the mask that gave `member` the most points (the first of equal counts, in mask
// order); -1 where no point of `member` used that view.
std::vector<int> DominantMasks(const std::vector<PointSource>& sources,
                               const std::vector<int>& member, int views) {
  std::vector<int> dominant(views, -1), best(views, 0);
  for (const auto& [key, count] : MaskCounts(sources, member)) {
    const int v = static_cast<int>(key >> 16);
    if (count > best[v]) {
      best[v] = count;
      dominant[v] = static_cast<int>(key & 0xFFFF);
    }
  }
  return dominant;
}

}  // namespace

std::vector<std::vector<int>> ClusterMembers(const std::vector<int>& labels) {
  int clusters = 0;
  for (int l : labels) clusters = std::max(clusters, l + 1);
  std::vector<std::vector<int>> members(clusters);
  for (std::size_t k = 0; k < labels.size(); ++k) {
    if (labels[k] >= 0) members[labels[k]].push_back(static_cast<int>(k));
  }
  return members;
}

int ViewsParted(const std::vector<int>& members, const std::vector<int>& parts,
                const std::vector<PointSource>& sources, int views) {
  std::vector<int> side[2];
  for (std::size_t k = 0; k < members.size(); ++k) side[parts[k]].push_back(members[k]);
  const std::vector<int> a = DominantMasks(sources, side[0], views);
  const std::vector<int> b = DominantMasks(sources, side[1], views);
  int parted = 0;
  for (int v = 0; v < views; ++v) parted += a[v] >= 0 && b[v] >= 0 && a[v] != b[v];
  return parted;
}

void RenumberLabels(std::vector<int>* labels) {
  std::unordered_map<int, int> map;
  for (int& l : *labels) {
    if (l < 0) continue;
    l = map.try_emplace(l, static_cast<int>(map.size())).first->second;
  }
}

namespace {

// Drops every non-empty cluster c for which drop_cluster(c, members, dominant) holds, given
// every cluster's members and DominantMasks (empty for an empty cluster), and renumbers.
template <typename Predicate>
void DropClustersWhere(const std::vector<PointSource>& sources, int views,
                       std::vector<int>* labels, Predicate drop_cluster) {
  const auto members = ClusterMembers(*labels);
  std::vector<std::vector<int>> dominant(members.size());
  for (std::size_t c = 0; c < members.size(); ++c) {
    if (!members[c].empty()) dominant[c] = DominantMasks(sources, members[c], views);
  }
  std::vector<char> drop(members.size(), 0);
  for (std::size_t c = 0; c < members.size(); ++c) {
    if (!members[c].empty()) drop[c] = drop_cluster(static_cast<int>(c), members, dominant);
  }
  for (int& label : *labels) {
    if (label >= 0 && drop[label]) label = -1;
  }
  RenumberLabels(labels);
}

}  // namespace

void KeepStrongMaskPairs(double share, SourcedCloud* cloud) {
  const std::size_t n = cloud->points.size();
  if (n == 0) return;
  std::unordered_map<std::uint32_t, int> pair_count, best_a, best_b;
  for (const PointSource& s : cloud->sources) {
    ++pair_count[(static_cast<std::uint32_t>(s.mask_a) << 16) | s.mask_b];
  }
  for (const auto& [key, c] : pair_count) {
    int& a = best_a[key >> 16];
    a = std::max(a, c);
    int& b = best_b[key & 0xFFFF];
    b = std::max(b, c);
  }
  std::size_t out = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const PointSource& s = cloud->sources[k];
    const int c = pair_count[(static_cast<std::uint32_t>(s.mask_a) << 16) | s.mask_b];
    if (c < share * best_a[s.mask_a] || c < share * best_b[s.mask_b]) {
      continue;
    }
    cloud->points[out] = cloud->points[k];
    cloud->sources[out] = s;
    ++out;
  }
  cloud->points.resize(out);
  cloud->sources.resize(out);
}

void DropSmallClusters(int min_points, std::vector<int>* labels) {
  for (const auto& m : ClusterMembers(*labels)) {
    if (static_cast<int>(m.size()) >= min_points) continue;
    for (int k : m) (*labels)[k] = -1;
  }
  RenumberLabels(labels);
}

void SplitByMasks(const std::vector<Eigen::Vector3f>& points,
                  const std::vector<PointSource>& sources, int views, int min_points,
                  int agree_views, std::vector<int>* labels) {
  const auto members = ClusterMembers(*labels);
  int next = static_cast<int>(members.size());
  for (const auto& m : members) {
    const auto counts = MaskCounts(sources, m);
    int best_view = -1, best_second = 0;
    for (std::size_t a = 0; a < counts.size();) {
      const int view = static_cast<int>(counts[a].first >> 16);
      int first = 0, second = 0;
      std::size_t b = a;
      for (; b < counts.size() && static_cast<int>(counts[b].first >> 16) == view; ++b) {
        const int c = counts[b].second;
        if (c > first) {
          second = first;
          first = c;
        } else if (c > second) {
          second = c;
        }
      }
      if (second >= min_points && second > best_second) {
        best_second = second;
        best_view = view;
      }
      a = b;
    }
    if (best_view < 0) continue;
    // The parts: v's masks with at least `min_points` points.
    std::vector<int> part_masks;
    for (const auto& [key, c] : counts) {
      if (static_cast<int>(key >> 16) == best_view && c >= min_points) {
        part_masks.push_back(static_cast<int>(key & 0xFFFF));
      }
    }
    const auto part_of = [&](int k) {
      const PointSource& s = sources[k];
      const int mask = s.view_a == best_view ? s.mask_a : s.view_b == best_view ? s.mask_b : -1;
      if (mask < 0) return -1;
      const auto it = std::find(part_masks.begin(), part_masks.end(), mask);
      return it == part_masks.end() ? -1 : static_cast<int>(it - part_masks.begin());
    };
    const int parts = static_cast<int>(part_masks.size());
    std::vector<int> part(m.size());
    for (std::size_t i = 0; i < m.size(); ++i) part[i] = part_of(m[i]);
    // Views that agree: the parts' dominant masks in view w differ.
    std::vector<std::vector<int>> of_part(parts);
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (part[i] >= 0) of_part[part[i]].push_back(m[i]);
    }
    std::vector<std::vector<int>> part_dominant;
    for (const auto& members_of_part : of_part) {
      part_dominant.push_back(DominantMasks(sources, members_of_part, views));
    }
    int agreeing = 1;
    for (int w = 0; w < views && agreeing < agree_views; ++w) {
      if (w == best_view) continue;
      std::vector<int> dominant;
      for (const auto& d : part_dominant) {
        if (d[w] >= 0) dominant.push_back(d[w]);
      }
      std::sort(dominant.begin(), dominant.end());
      if (std::unique(dominant.begin(), dominant.end()) - dominant.begin() >= 2) ++agreeing;
    }
    if (agreeing < agree_views) continue;
    std::vector<Eigen::Vector3f> mean(parts, Eigen::Vector3f::Zero());
    for (int p = 0; p < parts; ++p) {
      for (int k : of_part[p]) mean[p] += points[k];
      mean[p] /= static_cast<float>(of_part[p].size());
    }
    for (std::size_t i = 0; i < m.size(); ++i) {
      int p = part[i];
      if (p < 0) {
        float best = std::numeric_limits<float>::infinity();
        for (int q = 0; q < parts; ++q) {
          const float d = (points[m[i]] - mean[q]).squaredNorm();
          if (d < best) {
            best = d;
            p = q;
          }
        }
      }
      (*labels)[m[i]] = next + p;
    }
    next += parts;
  }
  RenumberLabels(labels);
}

void MergeByMasks(const std::vector<Eigen::Vector3f>& points,
                  const std::vector<PointSource>& sources, int views, double distance,
                  std::vector<int>* labels) {
  const auto members = ClusterMembers(*labels);
  const int n = static_cast<int>(members.size());
  if (n < 2) return;
  std::vector<Eigen::Vector3f> mean(n, Eigen::Vector3f::Zero());
  std::vector<std::vector<int>> dominant(n);
  for (int c = 0; c < n; ++c) {
    for (int k : members[c]) mean[c] += points[k];
    mean[c] /= static_cast<float>(members[c].size());
    dominant[c] = DominantMasks(sources, members[c], views);
  }
  std::vector<int> root(n);
  for (int c = 0; c < n; ++c) root[c] = c;
  const auto find = [&](int c) {
    while (root[c] != c) c = root[c] = root[root[c]];
    return c;
  };
  const float reach2 = static_cast<float>(distance * distance);
  bool merged = false;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if ((mean[a] - mean[b]).squaredNorm() > reach2) continue;
      int shared = 0, differ = 0;
      for (int v = 0; v < views; ++v) {
        if (dominant[a][v] < 0 || dominant[b][v] < 0) continue;
        ++shared;
        differ += dominant[a][v] != dominant[b][v];
      }
      if (shared == 0 || differ > 0) continue;
      const int ra = find(a), rb = find(b);
      if (ra != rb) {
        root[std::max(ra, rb)] = std::min(ra, rb);
        merged = true;
      }
    }
  }
  if (!merged) return;
  for (int& l : *labels) {
    if (l >= 0) l = find(l);
  }
  RenumberLabels(labels);
}

void DropUnownedClusters(const std::vector<PointSource>& sources, int min_own_views,
                         double own_share, std::vector<int>* labels) {
  const auto members = ClusterMembers(*labels);
  // (mask key, cluster, count) for every cluster, then the owner of each mask.
  std::vector<std::tuple<std::uint32_t, int, int>> all;
  for (std::size_t c = 0; c < members.size(); ++c) {
    for (const auto& [key, count] : MaskCounts(sources, members[c])) {
      all.emplace_back(key, static_cast<int>(c), count);
    }
  }
  std::sort(all.begin(), all.end());
  std::vector<std::vector<int>> owned_views(members.size());
  for (std::size_t a = 0; a < all.size();) {
    std::size_t b = a;
    int most = 0;
    for (; b < all.size() && std::get<0>(all[b]) == std::get<0>(all[a]); ++b) {
      most = std::max(most, std::get<2>(all[b]));
    }
    for (std::size_t k = a; k < b; ++k) {
      if (std::get<2>(all[k]) >= own_share * most) {
        owned_views[std::get<1>(all[k])].push_back(static_cast<int>(std::get<0>(all[k]) >> 16));
      }
    }
    a = b;
  }
  for (std::size_t c = 0; c < members.size(); ++c) {
    auto& v = owned_views[c];
    std::sort(v.begin(), v.end());
    const int views = static_cast<int>(std::unique(v.begin(), v.end()) - v.begin());
    if (views >= min_own_views) continue;
    for (int k : members[c]) (*labels)[k] = -1;
  }
  RenumberLabels(labels);
}

void DropCrossings(const std::vector<PointSource>& sources, int views, int shared_views,
                   std::vector<int>* labels) {
  if (shared_views <= 0) return;
  DropClustersWhere(sources, views, labels, [&](int c, const auto& members, const auto& dominant) {
    for (std::size_t l = 0; l < members.size(); ++l) {
      if (members[l].size() <= members[c].size()) continue;
      int same = 0, differ = 0;
      for (int v = 0; v < views; ++v) {
        if (dominant[c][v] < 0 || dominant[l][v] < 0) continue;
        ++(dominant[c][v] == dominant[l][v] ? same : differ);
      }
      if (same >= shared_views && differ <= 1) return true;
    }
    return false;
  });
}

void DropExplained(const std::vector<PointSource>& sources, int views, int min_views,
                   std::vector<int>* labels) {
  if (min_views <= 0) return;
  DropClustersWhere(sources, views, labels, [&](int c, const auto& members, const auto& dominant) {
    int used = 0, explained = 0;
    for (int v = 0; v < views; ++v) {
      if (dominant[c][v] < 0) continue;
      ++used;
      for (std::size_t l = 0; l < members.size(); ++l) {
        if (members[l].size() > members[c].size() && dominant[l][v] == dominant[c][v]) {
          ++explained;
          break;
        }
      }
    }
    return used >= min_views && explained == used;
  });
}

}  // namespace aviary::reconstruct_internal
