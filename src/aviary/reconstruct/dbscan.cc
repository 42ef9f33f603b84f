#include "aviary/reconstruct/dbscan.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "aviary/util/error.h"

// Why a hand-written grid: no Debian-packaged C++ library offers DBSCAN, and the k-d tree
// (nanoflann) radius search that this file used before spent most of the time in generic
// per-point queries that return whole neighbourhoods (1.7-4.5x scikit-learn's speed only, on
// real frames; the grid: 18-230x, docs/reconstruct.md). DBSCAN
// needs less than that: whether a point has min_samples neighbours (stop counting there), and
// whether two groups of core points touch (stop at the first pair). A uniform grid gives both
// with a bounded set of cells to look at, and a cell of side eps/sqrt(3) lets a cell with
// min_samples points make all its points core, and all its core points one cluster, with no
// distance computed (Gunawan 2013; de Berg, Gunawan and Roeloffzen 2017).
//
// Exactness. Distances are scikit-learn's: float64 from the float32 coordinates,
// (dx^2 + dy^2) + dz^2 compared with eps^2 by <= (its euclidean rdist; this file is compiled
// with -ffp-contract=off so that no FMA changes the rounding). The grid only decides which
// pairs are looked at; every decision that is not implied by the cell geometry is that
// distance test. The geometry carries margins far above the rounding of the cell
// coordinates (relative 1e-5 on the side, with at most 2^20 cells per axis, i.e. a rounding
// of < 1e-9 cells): two points of one cell are then < eps apart, and two points whose cells
// differ by more than `reach` on an axis are > eps apart. When the cloud spans more than 2^20
// fine cells on an axis (kilometres at eps 3 cm), the cells grow to >= eps, `reach` is 1 and
// cells no longer imply anything, so every pair is tested: slower, still exact.

namespace aviary {
namespace {

// scikit-learn's float64 euclidean rdist of two float32 points.
double SquaredDistance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const double dx = static_cast<double>(a.x()) - static_cast<double>(b.x());
  const double dy = static_cast<double>(a.y()) - static_cast<double>(b.y());
  const double dz = static_cast<double>(a.z()) - static_cast<double>(b.z());
  return dx * dx + dy * dy + dz * dz;
}

bool Finite(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

// Stable LSD radix sort of (key, value) pairs by key, 11 bits a pass, as many passes as
// max_key needs. The sorted pairs end in *keys, *values (pointers swapped with the buffers).
void RadixSort(std::size_t n, std::uint64_t max_key, std::uint64_t** keys, unsigned** values,
               std::uint64_t* keys2, unsigned* values2, unsigned* count) {
  constexpr int kBits = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kBits;
  std::uint64_t* k1 = *keys;
  unsigned* v1 = *values;
  for (int shift = 0; shift < 64 && (max_key >> shift) != 0; shift += kBits) {
    std::fill(count, count + kBuckets, 0u);
    for (std::size_t i = 0; i < n; ++i) ++count[(k1[i] >> shift) & (kBuckets - 1)];
    unsigned sum = 0;
    for (std::size_t b = 0; b < kBuckets; ++b) {
      const unsigned here = count[b];
      count[b] = sum;
      sum += here;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned to = count[(k1[i] >> shift) & (kBuckets - 1)]++;
      keys2[to] = k1[i];
      values2[to] = v1[i];
    }
    std::swap(k1, keys2);
    std::swap(v1, values2);
  }
  *keys = k1;
  *values = v1;
}

// Union-find over sorted positions; roots are the smallest position of their set (any rule
// would do: only the partition is used).
struct DisjointSets {
  unsigned* parent;
  unsigned Find(unsigned i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  }
  void Union(unsigned a, unsigned b) {
    a = Find(a);
    b = Find(b);
    if (a < b) parent[b] = a;
    if (b < a) parent[a] = b;
  }
};

// The buffers of one call, kept for the next call on the same thread: a frame's clustering
// allocated a few MB afresh, and the page faults of that memory cost more than the clustering
// itself (measured: 70% of the time at 25,000 points). Only capacity is kept, never content,
// so results do not depend on the thread or on earlier calls.
struct Workspace {
  std::vector<unsigned> order, moved, cell_start, hood_start, hood, far, cursor, core_end,
      parent, position;
  std::vector<std::uint64_t> keys, keys2, cell_key;
  std::vector<unsigned> values2, count;
  std::vector<double> xs, ys, zs;
  std::vector<char> core, moved_core;
  std::vector<int> root_label, label, cell_min_label;
};

// v's storage for n elements; what is in it is unspecified.
template <typename T>
T* Scratch(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
  return v.data();
}

}  // namespace

void DbscanOptions::Check() const {
  if (!(eps > 0) || !std::isfinite(eps)) ThrowInput("DBSCAN eps is {}; expected > 0", eps);
  if (min_samples < 1) ThrowInput("DBSCAN min_samples is {}; expected >= 1", min_samples);
}

std::vector<int> Dbscan(const std::vector<Eigen::Vector3f>& points, const DbscanOptions& options) {
  options.Check();
  const std::size_t n = points.size();
  std::vector<int> labels(n, -1);
  const double eps2 = options.eps * options.eps;
  const int min_samples = options.min_samples;
  thread_local Workspace w;

  // Points with a NaN or infinite coordinate are at no distance <= eps of anything, themselves
  // included (as in DbscanBruteForce): noise, left out of the grid.
  unsigned* order = Scratch(w.order, n);
  std::size_t m = 0;
  Eigen::Array3d lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (std::size_t i = 0; i < n; ++i) {
    if (!Finite(points[i])) continue;
    order[m++] = static_cast<unsigned>(i);
    const Eigen::Array3d p = points[i].cast<double>().array();
    lo = lo.min(p);
    hi = hi.max(p);
  }
  if (m == 0) return labels;

  // The grid (see the top of the file).
  constexpr double kMaxCells = 1 << 20;
  const double range = (hi - lo).maxCoeff();
  double side = options.eps / std::sqrt(3.0) * (1 - 1e-5);
  int reach = 2;
  bool dense = true;  // two points of one cell are within eps
  if (!(range / side <= kMaxCells)) {
    side = std::max(range / kMaxCells * (1 + 1e-6), options.eps * (1 + 1e-5));
    reach = 1;
    dense = false;
  }
  const double inv_side = 1 / side;
  const auto cell_of = [&](double v, int a) {
    return static_cast<std::uint64_t>(std::floor((v - lo[a]) * inv_side));
  };
  // Keys with `reach` empty cells of margin on every side, so that a neighbour's key is the
  // key plus a constant offset, and key order is (x, y, z) order. The largest cell coordinate
  // is the bounding box's: the same arithmetic, and it is monotonic.
  const std::uint64_t ny = cell_of(hi[1], 1) + 1 + 2 * reach;
  const std::uint64_t nz = cell_of(hi[2], 2) + 1 + 2 * reach;
  const std::uint64_t stride_x = ny * nz, stride_y = nz;
  std::uint64_t* keys = Scratch(w.keys, m);
  std::uint64_t max_key = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const Eigen::Vector3f& p = points[order[k]];
    keys[k] = (cell_of(p.x(), 0) + reach) * stride_x + (cell_of(p.y(), 1) + reach) * stride_y +
              (cell_of(p.z(), 2) + reach);
    max_key = std::max(max_key, keys[k]);
  }
  // Stable: within a cell, the original order.
  RadixSort(m, max_key, &keys, &order, Scratch(w.keys2, m), Scratch(w.values2, m),
            Scratch(w.count, 1 << 11));

  // Cells: runs of one key.
  w.cell_key.clear();
  w.cell_start.clear();
  for (std::size_t k = 0; k < m; ++k) {
    if (k == 0 || keys[k] != keys[k - 1]) {
      w.cell_key.push_back(keys[k]);
      w.cell_start.push_back(static_cast<unsigned>(k));
    }
  }
  const std::size_t cells = w.cell_key.size();
  w.cell_start.push_back(static_cast<unsigned>(m));
  const std::uint64_t* cell_key = w.cell_key.data();
  const unsigned* cell_start = w.cell_start.data();

  // Neighbour cells of each cell (within `reach` on every axis), the cell itself first, then
  // the 26 adjacent ones, then the rest: the order in which counting is most likely to reach
  // min_samples early. One sweep: for each (dx, dy) row the wanted keys grow with the cell's
  // key, so a cursor per row only moves forward (the rows next to the cell's own come first).
  w.cell_key.push_back(UINT64_MAX);  // a sentinel for the cursors
  cell_key = w.cell_key.data();
  unsigned* hood_start = Scratch(w.hood_start, cells + 1);
  {
    const int rows_per_axis = 2 * reach + 1, rows = rows_per_axis * rows_per_axis;
    const int max_hood = rows * rows_per_axis;
    std::int64_t row_offset[25];
    bool row_adjacent[25];
    int row = 0;
    for (int pass = 0; pass < 2; ++pass) {
      for (int dx = -reach; dx <= reach; ++dx) {
        for (int dy = -reach; dy <= reach; ++dy) {
          const bool adjacent = std::abs(dx) <= 1 && std::abs(dy) <= 1;
          if (adjacent != (pass == 0)) continue;
          row_offset[row] = dx * static_cast<std::int64_t>(stride_x) +
                            dy * static_cast<std::int64_t>(stride_y);
          row_adjacent[row++] = adjacent;
        }
      }
    }
    unsigned* cursor = Scratch(w.cursor, rows);
    std::fill(cursor, cursor + rows, 0u);
    unsigned* far = Scratch(w.far, max_hood);
    std::size_t used = 0;
    for (std::size_t c = 0; c < cells; ++c) {
      if (w.hood.size() < used + max_hood) w.hood.resize(2 * (used + max_hood));
      unsigned* out = w.hood.data() + used;
      unsigned* far_end = far;
      hood_start[c] = static_cast<unsigned>(used);
      *out++ = static_cast<unsigned>(c);
      for (int r = 0; r < rows; ++r) {
        const std::uint64_t centre = cell_key[c] + row_offset[r];
        unsigned q = cursor[r];
        while (cell_key[q] < centre - reach) ++q;
        cursor[r] = q;
        for (; cell_key[q] <= centre + reach; ++q) {
          if (q == c) continue;
          const auto dz = static_cast<std::int64_t>(cell_key[q] - centre);
          if (row_adjacent[r] && std::abs(dz) <= 1) {
            *out++ = q;
          } else {
            *far_end++ = q;
          }
        }
      }
      out = std::copy(far, far_end, out);
      used = out - w.hood.data();
    }
    hood_start[cells] = static_cast<unsigned>(used);
  }
  const unsigned* hood = w.hood.data();

  // Coordinates in sorted order, as scikit-learn sees them (float64 of the float32).
  double* xs = Scratch(w.xs, m);
  double* ys = Scratch(w.ys, m);
  double* zs = Scratch(w.zs, m);
  const auto load = [&] {
    for (std::size_t k = 0; k < m; ++k) {
      const Eigen::Vector3f& p = points[order[k]];
      xs[k] = p.x();
      ys[k] = p.y();
      zs[k] = p.z();
    }
  };
  load();
  const auto within = [&](std::size_t i, std::size_t j) {
    const double dx = xs[i] - xs[j], dy = ys[i] - ys[j], dz = zs[i] - zs[j];
    return dx * dx + dy * dy + dz * dz <= eps2;
  };

  // Core points: count the neighbourhood (itself included) until min_samples.
  char* core = Scratch(w.core, m);
  for (std::size_t c = 0; c < cells; ++c) {
    const unsigned begin = cell_start[c], end = cell_start[c + 1];
    const int own = static_cast<int>(end - begin);
    if (dense && own >= min_samples) {
      std::fill(core + begin, core + end, 1);
      continue;
    }
    for (unsigned i = begin; i < end; ++i) {
      int count = dense ? own : 0;
      for (unsigned h = hood_start[c] + (dense ? 1 : 0);
           h < hood_start[c + 1] && count < min_samples; ++h) {
        const unsigned nc = hood[h];
        for (unsigned j = cell_start[nc]; j < cell_start[nc + 1]; ++j) count += within(i, j);
      }
      core[i] = count >= min_samples;
    }
  }

  // Core points first in every cell (stable), so that the cluster and border passes look at
  // core points only.
  unsigned* core_end = Scratch(w.core_end, cells);
  {
    unsigned* moved = Scratch(w.moved, m);
    char* moved_core = Scratch(w.moved_core, m);
    for (std::size_t c = 0; c < cells; ++c) {
      unsigned to = cell_start[c];
      for (int pass = 1; pass >= 0; --pass) {
        for (unsigned k = cell_start[c]; k < cell_start[c + 1]; ++k) {
          if (core[k] != pass) continue;
          moved[to] = order[k];
          moved_core[to] = core[k];
          ++to;
        }
        if (pass == 1) core_end[c] = to;
      }
    }
    std::copy(moved, moved + m, order);
    std::copy(moved_core, moved_core + m, core);
    load();
  }

  // Clusters: connected components of core points at distance <= eps.
  DisjointSets sets{Scratch(w.parent, m)};
  for (std::size_t k = 0; k < m; ++k) sets.parent[k] = static_cast<unsigned>(k);
  for (std::size_t c = 0; c < cells; ++c) {
    const unsigned begin = cell_start[c], end = core_end[c];
    if (dense) {  // one cell's core points are one cluster
      for (unsigned i = begin + 1; i < end; ++i) sets.parent[i] = begin;
    } else {
      for (unsigned i = begin; i < end; ++i) {
        for (unsigned j = i + 1; j < end; ++j) {
          if (sets.Find(i) != sets.Find(j) && within(i, j)) sets.Union(i, j);
        }
      }
    }
  }
  for (std::size_t c = 0; c < cells; ++c) {
    const unsigned begin = cell_start[c], end = core_end[c];
    if (begin == end) continue;
    for (unsigned h = hood_start[c] + 1; h < hood_start[c + 1]; ++h) {
      const unsigned nc = hood[h];
      if (nc < c || cell_start[nc] == core_end[nc]) continue;  // each pair of cells once
      if (dense) {  // two cells are linked by any one pair within eps
        if (sets.Find(begin) == sets.Find(cell_start[nc])) continue;
        bool linked = false;
        for (unsigned i = begin; i < end && !linked; ++i) {
          for (unsigned j = cell_start[nc]; j < core_end[nc] && !linked; ++j) linked = within(i, j);
        }
        if (linked) sets.Union(begin, cell_start[nc]);
      } else {
        for (unsigned i = begin; i < end; ++i) {
          for (unsigned j = cell_start[nc]; j < core_end[nc]; ++j) {
            if (sets.Find(i) != sets.Find(j) && within(i, j)) sets.Union(i, j);
          }
        }
      }
    }
  }

  // Clusters numbered in the order of their lowest-index core point.
  unsigned* position = Scratch(w.position, n);
  std::fill(position, position + n, UINT_MAX);
  for (std::size_t k = 0; k < m; ++k) position[order[k]] = static_cast<unsigned>(k);
  int* root_label = Scratch(w.root_label, m);
  int* label = Scratch(w.label, m);
  std::fill(root_label, root_label + m, -1);
  int next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned k = position[i];
    if (k == UINT_MAX || !core[k]) continue;
    int& l = root_label[sets.Find(k)];
    if (l < 0) l = next++;
    label[k] = labels[i] = l;
  }

  // Borders: the lowest-numbered cluster among the core points within eps.
  int* cell_min_label = Scratch(w.cell_min_label, cells);
  for (std::size_t c = 0; c < cells; ++c) {
    cell_min_label[c] = INT_MAX;
    for (unsigned k = cell_start[c]; k < core_end[c]; ++k) {
      cell_min_label[c] = std::min(cell_min_label[c], label[k]);
    }
  }
  for (std::size_t c = 0; c < cells; ++c) {
    for (unsigned i = core_end[c]; i < cell_start[c + 1]; ++i) {
      int best = INT_MAX;
      for (unsigned h = hood_start[c]; h < hood_start[c + 1]; ++h) {
        const unsigned nc = hood[h];
        if (cell_min_label[nc] >= best) continue;
        for (unsigned j = cell_start[nc]; j < core_end[nc]; ++j) {
          if (label[j] < best && within(i, j)) best = label[j];
        }
      }
      if (best != INT_MAX) labels[order[i]] = best;
    }
  }
  return labels;
}

std::vector<int> DbscanBruteForce(const std::vector<Eigen::Vector3f>& points,
                                  const DbscanOptions& options) {
  options.Check();
  const double eps2 = options.eps * options.eps;
  // Independent of Dbscan()'s grid: cores first, then clusters as connected components of
  // cores numbered by their lowest index, then borders to the lowest-numbered cluster in
  // reach. Only the distance (scikit-learn's float64 rdist) is shared.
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
