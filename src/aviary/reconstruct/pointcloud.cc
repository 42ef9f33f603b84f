// The pointcloud method (docs/reconstruct.md): epipolar pixel pairs, trifocal check, linear
// triangulation, temporal ghost filter, DBSCAN, then the mask rules of mask_consistency.cc
// (every point knows the two masks it came from).
//
// Pairs are searched per pair of masks, never all pixels against all pixels. Every epipolar
// plane of cameras (i, j) contains their baseline; a pixel's plane is given by its ray's
// azimuth around the baseline axis, the same in both views for corresponding pixels. A mask
// is a cone of rays (mean direction + largest angle), whose azimuths fill an interval: two
// masks can only hold corresponding pixels when their intervals overlap (widened by eps_epi).
// Within such a mask pair, the pixels of the view-j mask are sorted by azimuth, and each
// sampled pixel p of the view-i mask looks only at the slice of azimuths that can lie
// within eps_epi pixels of its epipolar line, then checks that distance exactly.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "aviary/geometry/epipolar.h"
#include "aviary/reconstruct/methods.h"
#include "aviary/reconstruct/view_pixels.h"
#include "aviary/util/error.h"

namespace aviary::reconstruct_internal {
namespace {

constexpr double kPi = std::numbers::pi;

double Wrap(double a) {  // to (-pi, pi]
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

struct PairGeometry {
  int i = 0, j = 0;
  Eigen::Matrix3d f;       // x_j^T F x_i = 0 on ideal pixels
  Eigen::Vector3d axis;    // unit baseline, C_i - C_j
  Eigen::Vector3d u, w;    // completing a right-handed frame with axis
  double Azimuth(const Eigen::Vector3d& ray) const { return std::atan2(ray.dot(w), ray.dot(u)); }
  // Sine of the angle between a ray and the axis.
  double SinFromAxis(const Eigen::Vector3d& ray) const {
    return std::hypot(ray.dot(u), ray.dot(w));
  }
};

// Azimuth interval of a mask's cone: centre and half-width; half-width >= pi when the cone
// holds the axis (any azimuth).
struct Interval {
  double centre = 0, half = kPi;
  double min_sin = 0;  // smallest sine of a ray's angle from the axis in the cone
};

Interval ConeInterval(const PairGeometry& g, const MaskPixels& m) {
  Interval out;
  const double psi = std::acos(std::clamp(m.centre_ray.dot(g.axis), -1.0, 1.0));
  out.centre = g.Azimuth(m.centre_ray);
  if (psi <= m.cone_angle || psi >= kPi - m.cone_angle) return out;
  out.half = std::asin(std::min(1.0, std::sin(m.cone_angle) / std::sin(psi)));
  out.min_sin = std::min(std::sin(psi - m.cone_angle), std::sin(psi + m.cone_angle));
  return out;
}

class Pointcloud : public Reconstructor {
 public:
  Pointcloud(std::vector<Camera> cameras, const ReconstructOptions& options)
      : options_(options), volume_(options), cameras_(std::move(cameras)) {
    for (const Camera& c : cameras_) views_.emplace_back(c);
    if (!options_.occluders.empty()) {
      occluders_ = ReadOccluders(options_.occluders);
      for (ViewGeometry& v : views_) v.SetOccluders(occluders_, options_.occluder_margin);
    }
    const int n = static_cast<int>(views_.size());
    if (n > 255) ThrowInput("the pointcloud method takes at most 255 views; the detections have {}", n);
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        PairGeometry g;
        g.i = i;
        g.j = j;
        g.f = FundamentalMatrix(views_[i].camera(), views_[j].camera());
        g.axis = (views_[i].centre() - views_[j].centre());
        if (g.axis.norm() < 1e-9) continue;  // coincident centres: no parallax, no pair
        g.axis.normalize();
        const Eigen::Vector3d any =
            std::abs(g.axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
        g.u = g.axis.cross(any).normalized();
        g.w = g.axis.cross(g.u);
        pairs_.push_back(g);
      }
    }
    pixels_.resize(views_.size());
  }

  std::optional<CandidateFrame> Push(const DetectionFrame& frame) override {
    AVIARY_CHECK(frame.views.size() == views_.size());
    AVIARY_CHECK(!have_current_ || frame.frame > current_.frame);
    for (std::size_t v = 0; v < frame.views.size(); ++v) {
      if (frame.views[v].size() > 65535) {
        ThrowInput("frame {}, view {}: {} masks; the pointcloud method takes at most 65535 per view",
                   frame.frame.value(), v, frame.views[v].size());
      }
    }
    Held next{frame.frame, Cloud(frame), nullptr};
    next.grid = std::make_unique<PointGrid>(next.cloud.points, options_.ghost_radius);
    std::optional<CandidateFrame> out;
    if (have_current_) {
      const bool consecutive = next.frame.value() == current_.frame.value() + 1;
      out = Finish(consecutive ? next.grid.get() : nullptr);
      previous_ = std::move(current_);
    }
    current_ = std::move(next);
    have_current_ = true;
    return out;
  }

  long cnn_masks_on_occluders() const override { return cnn_masks_on_occluders_; }

  std::vector<CandidateFrame> Flush() override {
    std::vector<CandidateFrame> out;
    if (have_current_) out.push_back(Finish(nullptr));
    have_current_ = false;
    previous_ = Held{};
    current_ = Held{};
    return out;
  }

 private:
  struct Held {
    frame_t frame{-1};
    SourcedCloud cloud;
    std::unique_ptr<PointGrid> grid;
  };

  // Filters, clusters and outputs current_, with previous_ if it is the frame before.
  CandidateFrame Finish(const PointGrid* next_grid) {
    const bool previous_ok =
        previous_.grid && previous_.frame.value() == current_.frame.value() - 1;
    const std::vector<char> keep = GhostFilter(
        current_.cloud.points, previous_ok ? previous_.grid.get() : nullptr, next_grid);
    FramePoints kept;
    kept.frame = current_.frame;
    std::vector<PointSource> sources;
    for (std::size_t k = 0; k < keep.size(); ++k) {
      if (!keep[k]) continue;
      kept.points.push_back(current_.cloud.points[k]);
      sources.push_back(current_.cloud.sources[k]);
    }
    bool any_weak = false;
    for (const PointSource& s : sources) any_weak = any_weak || s.weak;
    if (!options_.weak_joint && any_weak) {
      kept.labels = ClusterApart(kept.points, sources);
    } else {
      kept.labels = Cluster(kept.points, sources);
    }
    if (options_.min_own_views > 0) {
      DropUnownedClusters(sources, options_.min_own_views, options_.own_share, &kept.labels);
    }
    DropCrossings(sources, static_cast<int>(views_.size()), options_.crossing_shared_views,
                  &kept.labels);
    DropExplained(sources, static_cast<int>(views_.size()), options_.explained_views,
                  &kept.labels);
    CandidateFrame out;
    out.frame = current_.frame;
    out.candidates = CandidatesFromClusters(kept.points, kept.labels, &sources);
    if (points_callback_) points_callback_(kept);
    return out;
  }

  // DBSCAN, the split of wide clusters, the drop of small ones, then the split and merge by
  // masks: the labels of `points` before the ownership rule.
  std::vector<int> Cluster(const std::vector<Eigen::Vector3f>& points,
                           const std::vector<PointSource>& sources) const {
    std::vector<int> labels = Dbscan(points, options_.dbscan);
    SplitLargeClusters(points, &labels);
    DropSmallClusters(options_.min_cluster_points, &labels);
    const int views = static_cast<int>(views_.size());
    if (options_.mask_split_views > 0) {
      SplitByMasks(points, sources, views, options_.min_cluster_points, options_.mask_split_views,
                   &labels);
    }
    if (options_.mask_merge_distance > 0) {
      MergeByMasks(points, sources, views, options_.mask_merge_distance, &labels);
    }
    // Last: the merge by masks would join the halves again (their means are nearer than
    // mask_merge_distance).
    if (options_.halve_extent > 0) HalveLongClusters(points, sources, &labels);
    return labels;
  }

  // Unless ReconstructOptions::weak_joint: the strong points and the weak points are clustered
  // apart (Cluster on each), and a weak cluster with a point within DBSCAN's eps of a point
  // of a strong cluster (one DBSCAN would have joined to it) is dropped: it is the weakly
  // seen fringe of a bird the strong points already have. Weak points thus add candidates
  // only where no bird has a strong cloud; they can neither join two birds' strong clouds
  // into one (a bridge of weak points between perched neighbours) nor pull a strong
  // candidate's centre. The price: a weakly seen bird whose cloud touches a strongly seen
  // neighbour's is dropped with the fringe (docs/reconstruct.md "Weak points apart").
  std::vector<int> ClusterApart(const std::vector<Eigen::Vector3f>& points,
                                const std::vector<PointSource>& sources) const {
    std::vector<int> index[2];  // [weak]: indices into points
    std::vector<int> part_labels[2];
    std::vector<Eigen::Vector3f> part_points[2];
    for (int w = 0; w < 2; ++w) {
      std::vector<PointSource> part_sources;
      for (std::size_t k = 0; k < points.size(); ++k) {
        if (sources[k].weak != (w == 1)) continue;
        index[w].push_back(static_cast<int>(k));
        part_points[w].push_back(points[k]);
        part_sources.push_back(sources[k]);
      }
      part_labels[w] = Cluster(part_points[w], part_sources);
    }
    std::vector<Eigen::Vector3f> strong_clustered;
    int strong_clusters = 0;
    for (std::size_t k = 0; k < part_points[0].size(); ++k) {
      if (part_labels[0][k] < 0) continue;
      strong_clustered.push_back(part_points[0][k]);
      strong_clusters = std::max(strong_clusters, part_labels[0][k] + 1);
    }
    const PointGrid strong_grid(strong_clustered, options_.dbscan.eps);
    const auto weak_members = ClusterMembers(part_labels[1]);
    std::vector<char> fringe(weak_members.size(), 0);
    for (std::size_t c = 0; c < weak_members.size(); ++c) {
      for (int k : weak_members[c]) {
        if (strong_grid.AnyWithin(part_points[1][k])) {
          fringe[c] = 1;
          break;
        }
      }
    }
    std::vector<int> labels(points.size(), -1);
    for (std::size_t k = 0; k < index[0].size(); ++k) labels[index[0][k]] = part_labels[0][k];
    for (std::size_t k = 0; k < index[1].size(); ++k) {
      const int l = part_labels[1][k];
      if (l >= 0 && !fringe[l]) labels[index[1][k]] = strong_clusters + l;
    }
    RenumberLabels(&labels);
    return labels;
  }

  // The axis-aligned box around the points `members`.
  static Eigen::AlignedBox3f BoxOf(const std::vector<Eigen::Vector3f>& points,
                                   const std::vector<int>& members) {
    Eigen::AlignedBox3f box;
    for (int k : members) box.extend(points[k]);
    return box;
  }

  static std::vector<Eigen::Vector3f> Gather(const std::vector<Eigen::Vector3f>& points,
                                             const std::vector<int>& members) {
    std::vector<Eigen::Vector3f> out;
    out.reserve(members.size());
    for (int k : members) out.push_back(points[k]);
    return out;
  }

  // Birds perched side by side (12 cm apart) chain into one DBSCAN cluster. A cluster wider
  // than `split_extent` on some axis is clustered again with half the eps (the same
  // min_samples), up to `split_depth` times; its parts replace it when at least two of them
  // have min_cluster_points.
  void SplitLargeClusters(const std::vector<Eigen::Vector3f>& points, std::vector<int>* labels) const {
    DbscanOptions d = options_.dbscan;
    for (int depth = 0; depth < options_.split_depth; ++depth) {
      d.eps *= 0.5;
      // min_samples stays: halving eps alone already asks for 8x the density.
      const std::vector<std::vector<int>> members = ClusterMembers(*labels);
      int next = static_cast<int>(members.size());
      bool changed = false;
      for (const auto& m : members) {
        if (m.empty() || BoxOf(points, m).sizes().maxCoeff() <= options_.split_extent) continue;
        const std::vector<Eigen::Vector3f> sub = Gather(points, m);
        std::vector<int> parts = Dbscan(sub, d);
        int n_parts = 0;
        std::vector<int> sizes;
        for (int l : parts) {
          if (l >= static_cast<int>(sizes.size())) sizes.resize(l + 1, 0);
          if (l >= 0) ++sizes[l];
        }
        for (int s : sizes) n_parts += s >= options_.min_cluster_points;
        if (n_parts < 2) continue;
        if (!options_.split_shave) AssignToNearestPart(sub, options_.min_cluster_points, &parts);
        for (std::size_t k = 0; k < m.size(); ++k) {
          (*labels)[m[k]] = parts[k] < 0 ? -1 : next + parts[k];
        }
        next += static_cast<int>(sizes.size());
        changed = true;
      }
      if (!changed) break;
      RenumberLabels(labels);
    }
  }

  // A cluster still longer than `halve_extent` on some axis after the finer clusterings and
  // the split and merge by masks is cut in two along its principal axis
  // (HalveAlongPrincipalAxis), up to split_depth times and at least once: two birds perched
  // side by side whose clouds touch (a bird's cloud is at most about its length, 0.2 m, with
  // its fringe).
  //
  // With halve_mask_views > 0 the cut must also part masks: in at least that many views the
  // two halves' points come mostly from different masks of the view (two birds are two masks
  // in some view; the halves of one bird's long cloud share its masks in every view).
  void HalveLongClusters(const std::vector<Eigen::Vector3f>& points,
                         const std::vector<PointSource>& sources,
                         std::vector<int>* labels) const {
    const int views = static_cast<int>(views_.size());
    for (int depth = 0; depth < std::max(1, options_.split_depth); ++depth) {
      const std::vector<std::vector<int>> members = ClusterMembers(*labels);
      int next = static_cast<int>(members.size());
      bool changed = false;
      for (const auto& m : members) {
        if (m.empty()) continue;
        const Eigen::AlignedBox3f box = BoxOf(points, m);
        if (box.sizes().maxCoeff() <= options_.halve_extent) continue;
        if (options_.halve_floor > 0 && box.min().z() < options_.volume[2] + options_.halve_floor) {
          continue;
        }
        const std::vector<Eigen::Vector3f> sub = Gather(points, m);
        std::vector<int> parts;
        if (!HalveAlongPrincipalAxis(sub, options_.min_cluster_points, &parts)) continue;
        if (options_.halve_mask_views > 0 &&
            ViewsParted(m, parts, sources, views) < options_.halve_mask_views) {
          continue;
        }
        for (std::size_t k = 0; k < m.size(); ++k) {
          if (parts[k] == 1) (*labels)[m[k]] = next;
        }
        ++next;
        changed = true;
      }
      if (!changed) break;
      RenumberLabels(labels);
    }
  }

  // The raw cloud of one frame: every kept pixel pair's point, pair by pair in (i, j) order.
  SourcedCloud Cloud(const DetectionFrame& frame) {
    const int n = static_cast<int>(views_.size());
    const auto fill = [&](int v) {
      pixels_[v].Fill(views_[v], frame.views[v], options_.veto_margin,
                       occluders_.empty() ? 0.0 : options_.occluder_mask_share);
    };
    const auto pair = [&](int k) {
      per_pair_[k].clear();
      MatchPair(pairs_[k], &per_pair_[k]);
      if (options_.pair_share > 0) KeepStrongMaskPairs(options_.pair_share, &per_pair_[k]);
    };
    per_pair_.resize(pairs_.size());
    if (options_.threads == 1) {
      for (int v = 0; v < n; ++v) fill(v);
      for (std::size_t k = 0; k < pairs_.size(); ++k) pair(static_cast<int>(k));
    } else {
      tbb::task_arena arena(options_.threads > 0 ? options_.threads
                                                 : tbb::task_arena::automatic);
      arena.execute([&] {
        tbb::parallel_for(0, n, fill);
        tbb::parallel_for(0, static_cast<int>(pairs_.size()), pair);
      });
    }
    for (int v = 0; v < n; ++v) cnn_masks_on_occluders_ += pixels_[v].dropped_on_occluders;
    SourcedCloud cloud;
    for (const auto& p : per_pair_) {
      cloud.points.insert(cloud.points.end(), p.points.begin(), p.points.end());
      cloud.sources.insert(cloud.sources.end(), p.sources.begin(), p.sources.end());
    }
    return cloud;
  }

  // Pixels p tried for a mask pair: --max-samples-per-mask, or --few-view-samples where the
  // crossing of the two masks' centre rays lies in the volume and at most three views see
  // it. A bird's cloud is the union of its mask pairs' points: one that three views see has
  // three pairs to make it where one that six see has fifteen, and with the same samples per
  // pair its cloud is too thin for DBSCAN (min_samples within eps).
  int SamplesOf(const PairGeometry& g, const MaskPixels& a, const MaskPixels& b) const {
    const int base = options_.max_samples_per_mask;
    if (options_.few_view_samples <= base) return base;
    Eigen::Vector3d x;
    if (!TriangulateRays(views_[g.i].camera(), a.centre_ray, views_[g.j].camera(), b.centre_ray,
                         &x) ||
        !volume_.Contains(x)) {
      return base;
    }
    int seeing = 0;
    for (const ViewGeometry& v : views_) seeing += v.camera().Sees(x);
    return seeing <= 3 ? options_.few_view_samples : base;
  }

  void MatchPair(const PairGeometry& g, SourcedCloud* out) const {
    const ViewPixels& a = pixels_[g.i];
    const ViewPixels& b = pixels_[g.j];
    if (a.masks.empty() || b.masks.empty()) return;
    // The trifocal check counts vetoes up to the larger of the two rules' bounds.
    const int most_vetoes = std::max(options_.max_vetoes, options_.weak_max_vetoes);
    const Camera& cam_a = views_[g.i].camera();
    const Camera& cam_b = views_[g.j].camera();
    // Largest azimuth change a pixel at sine s from the axis makes when it moves eps_epi
    // pixels off the plane: ~eps / (f s); 1.5x for the pixel scale's variation in the image.
    const double tol_scale = 1.5 * options_.eps_epi / views_[g.j].min_focal();
    std::vector<Interval> ia(a.masks.size()), ib(b.masks.size());
    for (std::size_t m = 0; m < a.masks.size(); ++m) ia[m] = ConeInterval(g, a.masks[m]);
    for (std::size_t m = 0; m < b.masks.size(); ++m) ib[m] = ConeInterval(g, b.masks[m]);
    // A b mask's pixels in the order of their azimuth relative to its cone's centre (equal
    // azimuths by pixel): the azimuths, the pixels and their ideal coordinates, read in turn
    // by the scans.
    std::vector<double> azimuth, sorted_azimuth, sorted_x, sorted_y;
    std::vector<int> order, sorted_pixel;
    SortScratch scratch;
    std::vector<int> matched;
    for (std::size_t mb = 0; mb < b.masks.size(); ++mb) {
      const MaskPixels& mask_b = b.masks[mb];
      if (mask_b.end == mask_b.begin) continue;
      const Interval& jb = ib[mb];
      const bool full_b = jb.half >= kPi || jb.min_sin <= tol_scale;
      const double tol_b = full_b ? kPi : tol_scale / jb.min_sin;
      bool sorted_ready = false;
      for (std::size_t ma = 0; ma < a.masks.size(); ++ma) {
        const MaskPixels& mask_a = a.masks[ma];
        const int count = mask_a.end - mask_a.begin;
        if (count == 0) continue;
        const Interval& ja = ia[ma];
        if (!full_b && ja.half < kPi &&
            std::abs(Wrap(ja.centre - jb.centre)) > ja.half + jb.half + tol_b) {
          continue;  // the epipolar bands do not meet
        }
        if (!sorted_ready) {
          azimuth.clear();
          for (int q = mask_b.begin; q < mask_b.end; ++q) {
            azimuth.push_back(Wrap(g.Azimuth(b.pixels[q].ray) - jb.centre));
          }
          SortedOrder(azimuth, &order, &scratch);
          const std::size_t n = order.size();
          sorted_azimuth.resize(n);
          sorted_pixel.resize(n);
          sorted_x.resize(n);
          sorted_y.resize(n);
          for (std::size_t k = 0; k < n; ++k) {
            const int q = mask_b.begin + order[k];
            sorted_azimuth[k] = azimuth[order[k]];
            sorted_pixel[k] = q;
            sorted_x[k] = b.pixels[q].ideal.x();
            sorted_y[k] = b.pixels[q].ideal.y();
          }
          sorted_ready = true;
        }
        const int samples = SamplesOf(g, mask_a, mask_b);
        const int stride = (count + samples - 1) / samples;
        for (int p = mask_a.begin; p < mask_a.end; p += stride) {
          const ActivePixel& pa = a.pixels[p];
          Eigen::Vector3d line = g.f * Eigen::Vector3d(pa.ideal.x(), pa.ideal.y(), 1);
          const double norm = std::hypot(line.x(), line.y());
          if (!(norm > 0)) continue;
          line /= norm;
          // The q within eps_epi of p's line, then at most max_matches_per_pixel of them,
          // evenly spaced along the line (azimuth order): a bird's pixel pairs are many
          // times redundant and the cloud only needs to fill its shape.
          // Without branches: every tested q is written, and kept when it is near the line
          // (a quarter of those tested on s8's fused masks, at random: the branch was
          // mispredicted).
          int m = 0;
          const double lx = line.x(), ly = line.y(), lz = line.z(), eps = options_.eps_epi;
          if (full_b) {
            if (matched.size() < std::size_t(mask_b.end - mask_b.begin)) {
              matched.resize(mask_b.end - mask_b.begin);  // grown only: room, not content
            }
            int* out = matched.data();
            for (int q = mask_b.begin; q < mask_b.end; ++q) {
              const ActivePixel& pb = b.pixels[q];
              out[m] = q;
              m += std::abs(lx * pb.ideal.x() + ly * pb.ideal.y() + lz) <= eps;
            }
          } else {
            // The q whose azimuth lies in [rel - tol_b, rel + tol_b], in azimuth order.
            const double rel = Wrap(g.Azimuth(pa.ray) - jb.centre);
            const auto first = std::lower_bound(sorted_azimuth.begin(), sorted_azimuth.end(),
                                                rel - tol_b);
            const auto last = std::upper_bound(first, sorted_azimuth.end(), rel + tol_b);
            const int k0 = static_cast<int>(first - sorted_azimuth.begin());
            const int k1 = static_cast<int>(last - sorted_azimuth.begin());
            if (matched.size() < std::size_t(std::max(0, k1 - k0))) matched.resize(k1 - k0);
            int* out = matched.data();
            for (int k = k0; k < k1; ++k) {
              out[m] = sorted_pixel[k];
              m += std::abs(lx * sorted_x[k] + ly * sorted_y[k] + lz) <= eps;
            }
          }
          const int keep = std::min(m, options_.max_matches_per_pixel);
          for (int k = 0; k < keep; ++k) {
            const ActivePixel& pb = b.pixels[matched[(2 * k + 1) * m / (2 * keep)]];
            Eigen::Vector3d x;
            if (!TriangulateRays(cam_a, pa.ray, cam_b, pb.ray, &x) || !volume_.Contains(x)) continue;
            if (!(cam_a.Depth(x) > 0) || !(cam_b.Depth(x) > 0)) continue;
            // Trifocal check: views that see X vote, active (confirm) or not (veto); a view
            // that does not see X does not vote, nor does one whose sight line to X passes
            // through an occluder (unless X is at the occluder itself: a shadow on a tray,
            // the top of a perch).
            int confirming = 0, vetoes = 0, occluded = 0;
            int at_occluder = -1;  // whether X is within the margin of an occluder; -1: not known
            for (int v = 0; v < static_cast<int>(views_.size()) && vetoes <= most_vetoes; ++v) {
              if (v == g.i || v == g.j) continue;
              const Camera& cv = views_[v].camera();
              const auto pixel = cv.SeenPixel(x);
              if (!pixel) continue;
              if (pixels_[v].IsActive(views_[v], *pixel)) {
                ++confirming;
                continue;
              }
              if (pixels_[v].IsNear(views_[v], *pixel)) continue;
              if (views_[v].Hidden(*pixel, x, options_.occluder_margin)) {
                if (at_occluder < 0) {
                  at_occluder = NearOccluder(occluders_, x, options_.occluder_margin) ? 1 : 0;
                }
                if (at_occluder == 0) {
                  ++occluded;
                  continue;
                }
              }
              ++vetoes;
            }
            const int needed =
                options_.min_confirming_views + options_.confirmations_per_veto * vetoes;
            const bool strong = (confirming >= needed && vetoes <= options_.max_vetoes) ||
                                (options_.occluded_pair_views > 0 && confirming == 0 &&
                                 vetoes == 0 && occluded >= options_.occluded_pair_views);
            const bool weak = !strong && options_.weak_max_vetoes > 0 &&
                              confirming >= options_.min_confirming_views &&
                              vetoes <= options_.weak_max_vetoes;
            if (strong || weak) {
              out->points.push_back(x.cast<float>());
              out->sources.push_back({static_cast<std::uint8_t>(g.i),
                                      static_cast<std::uint8_t>(g.j),
                                      static_cast<std::uint16_t>(ma),
                                      static_cast<std::uint16_t>(mb), weak});
            }
          }
        }
      }
    }
  }

  ReconstructOptions options_;
  GrownVolume volume_;
  std::vector<Camera> cameras_;  // views_ point into it
  std::vector<ViewGeometry> views_;
  Occluders occluders_;  // ReconstructOptions::occluders, read once
  std::vector<PairGeometry> pairs_;
  std::vector<ViewPixels> pixels_;
  std::vector<SourcedCloud> per_pair_;
  Held previous_, current_;
  bool have_current_ = false;
  long cnn_masks_on_occluders_ = 0;
};

}  // namespace

// Eigen's eigen-solver for the axis; the 1-D cut by prefix sums over the sorted projections
// (no library does this small step).
bool HalveAlongPrincipalAxis(const std::vector<Eigen::Vector3f>& points, int min_points,
                             std::vector<int>* parts) {
  const int n = static_cast<int>(points.size());
  const int least = std::max(1, min_points);  // points on each side
  if (n < 2 * least) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p.cast<double>();
  mean /= n;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    covariance += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  const Eigen::Vector3d axis = solver.eigenvectors().col(2);  // largest eigenvalue last
  std::vector<std::pair<double, int>> along(n);
  for (int k = 0; k < n; ++k) along[k] = {(points[k].cast<double>() - mean).dot(axis), k};
  std::sort(along.begin(), along.end());
  // The first `left` points on one side: SSE = sum x^2 - (sum x)^2 / count on each side.
  std::vector<double> sum(n + 1, 0), squares(n + 1, 0);
  for (int k = 0; k < n; ++k) {
    sum[k + 1] = sum[k] + along[k].first;
    squares[k + 1] = squares[k] + along[k].first * along[k].first;
  }
  int best_left = least;
  double best = std::numeric_limits<double>::infinity();
  for (int left = least; left <= n - least; ++left) {
    const double s1 = sum[left], s2 = sum[n] - sum[left];
    const double sse = squares[left] - s1 * s1 / left + (squares[n] - squares[left]) -
                       s2 * s2 / (n - left);
    if (sse < best) {
      best = sse;
      best_left = left;
    }
  }
  parts->assign(n, 1);
  for (int k = 0; k < best_left; ++k) (*parts)[along[k].second] = 0;
  return true;
}

// Brute force: only clusters wider than split_extent come here, a few hundred points each.
void AssignToNearestPart(const std::vector<Eigen::Vector3f>& points, int min_points,
                         std::vector<int>* parts) {
  std::vector<int> sizes;
  for (int l : *parts) {
    if (l < 0) continue;
    if (l >= static_cast<int>(sizes.size())) sizes.resize(l + 1, 0);
    ++sizes[l];
  }
  const auto big = [&](int l) { return l >= 0 && sizes[l] >= min_points; };
  std::vector<int> seeds;
  for (std::size_t j = 0; j < points.size(); ++j) {
    if (big((*parts)[j])) seeds.push_back(static_cast<int>(j));
  }
  if (seeds.empty()) return;
  // In place: only points outside the large parts change, and only the large parts' labels
  // are read.
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (big((*parts)[k])) continue;
    float best = std::numeric_limits<float>::infinity();
    int label = (*parts)[k];
    for (int j : seeds) {
      const float d = (points[k] - points[j]).squaredNorm();
      if (d < best) {
        best = d;
        label = (*parts)[j];
      }
    }
    (*parts)[k] = label;
  }
}

bool TriangulateRays(const Camera& a, const Eigen::Vector3d& ray_a, const Camera& b,
                     const Eigen::Vector3d& ray_b, Eigen::Vector3d* point) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (const auto& [cam, ray] : {std::pair{&a, &ray_a}, std::pair{&b, &ray_b}}) {
    const Eigen::Matrix3d& r = cam->cam_from_world().rotation;
    const Eigen::Vector3d& t = cam->cam_from_world().translation;
    const Eigen::Vector3d d = r * *ray;
    if (!(d.z() > 0)) return false;
    const double x = d.x() / d.z(), y = d.y() / d.z();
    // x (r3 . X + t3) - (r1 . X + t1) = 0, and the same for y.
    const Eigen::Vector3d row1 = x * r.row(2).transpose() - r.row(0).transpose();
    const Eigen::Vector3d row2 = y * r.row(2).transpose() - r.row(1).transpose();
    const double rhs1 = t.x() - x * t.z(), rhs2 = t.y() - y * t.z();
    ata += row1 * row1.transpose() + row2 * row2.transpose();
    atb += row1 * rhs1 + row2 * rhs2;
  }
  // Closed-form 3x3 inverse (Eigen's fixed-size path): parallel rays make A^T A singular,
  // caught by its determinant relative to its scale.
  // The scale cubed by multiplication, not std::pow (4% of reconstruction's time on fused
  // masks; only a determinant within an ulp of the bound could tell the two apart).
  Eigen::Matrix3d inverse;
  double determinant = 0;
  bool invertible = false;
  const double trace = ata.trace();
  ata.computeInverseAndDetWithCheck(inverse, determinant, invertible,
                                    1e-12 * (trace * trace * trace));
  if (!invertible) return false;
  *point = inverse * atb;
  return point->allFinite();
}

void SortedOrder(const std::vector<double>& values, std::vector<int>* order,
                 SortScratch* scratch) {
  const std::size_t n = values.size();
  std::vector<std::uint64_t>& keys = scratch->keys;
  std::vector<std::uint64_t>& other_keys = scratch->other_keys;
  std::vector<int>& other_order = scratch->other_order;
  keys.resize(n);
  other_keys.resize(n);
  order->resize(n);
  other_order.resize(n);
  // Per digit, how many keys hold each value, all eight digits in one pass.
  std::array<std::array<std::uint32_t, 256>, 8> counts{};
  constexpr std::uint64_t kSign = std::uint64_t{1} << 63;
  for (std::size_t k = 0; k < n; ++k) {
    // + 0.0 turns -0 into +0 (they compare equal); negatives reversed, positives above them.
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(values[k] + 0.0);
    const std::uint64_t key = (bits & kSign) ? ~bits : (bits | kSign);
    keys[k] = key;
    (*order)[k] = static_cast<int>(k);
    for (int d = 0; d < 8; ++d) ++counts[d][(key >> (8 * d)) & 0xFF];
  }
  for (int d = 0; d < 8; ++d) {
    const int shift = 8 * d;
    if (n == 0 || counts[d][(keys[0] >> shift) & 0xFF] == n) continue;  // one digit for all
    std::array<std::uint32_t, 256> start;
    std::uint32_t sum = 0;
    for (int v = 0; v < 256; ++v) {
      start[v] = sum;
      sum += counts[d][v];
    }
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t to = start[(keys[k] >> shift) & 0xFF]++;
      other_keys[to] = keys[k];
      other_order[to] = (*order)[k];
    }
    keys.swap(other_keys);
    order->swap(other_order);
  }
}

std::uint64_t PointGrid::Key(long x, long y, long z) {
  const auto part = [](long v) { return static_cast<std::uint64_t>(v + (1L << 20)) & 0x1FFFFF; };
  return (part(x) << 42) | (part(y) << 21) | part(z);
}

PointGrid::PointGrid(const std::vector<Eigen::Vector3f>& points, double radius)
    : radius_(static_cast<float>(radius)), radius2_(static_cast<float>(radius * radius)) {
  std::vector<std::pair<std::uint64_t, int>> keyed(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3f& p = points[k];
    keyed[k] = {Key(std::lround(std::floor(p.x() / radius_)), std::lround(std::floor(p.y() / radius_)),
                    std::lround(std::floor(p.z() / radius_))),
                static_cast<int>(k)};
  }
  std::sort(keyed.begin(), keyed.end());
  points_.reserve(points.size());
  for (std::size_t k = 0; k < keyed.size(); ++k) {
    if (k == 0 || keyed[k].first != keyed[k - 1].first) {
      cells_.push_back({keyed[k].first, {static_cast<int>(k), static_cast<int>(k)}});
    }
    cells_.back().second.second = static_cast<int>(k) + 1;
    points_.push_back(points[keyed[k].second]);
  }
}

bool PointGrid::AnyWithin(const Eigen::Vector3f& p) const {
  const long cx = std::lround(std::floor(p.x() / radius_)),
             cy = std::lround(std::floor(p.y() / radius_)),
             cz = std::lround(std::floor(p.z() / radius_));
  for (long dx = -1; dx <= 1; ++dx) {
    for (long dy = -1; dy <= 1; ++dy) {
      for (long dz = -1; dz <= 1; ++dz) {
        const std::uint64_t key = Key(cx + dx, cy + dy, cz + dz);
        auto it = std::lower_bound(cells_.begin(), cells_.end(), key,
                                   [](const auto& cell, std::uint64_t k) { return cell.first < k; });
        if (it == cells_.end() || it->first != key) continue;
        for (int k = it->second.first; k < it->second.second; ++k) {
          if ((points_[k] - p).squaredNorm() <= radius2_) return true;
        }
      }
    }
  }
  return false;
}

std::vector<char> GhostFilter(const std::vector<Eigen::Vector3f>& points, const PointGrid* previous,
                              const PointGrid* next) {
  std::vector<char> keep(points.size(), 0);
  for (std::size_t k = 0; k < points.size(); ++k) {
    keep[k] = (previous && previous->AnyWithin(points[k])) || (next && next->AnyWithin(points[k]));
  }
  return keep;
}

std::vector<Candidate> CandidatesFromClusters(const std::vector<Eigen::Vector3f>& points,
                                              const std::vector<int>& labels,
                                              const std::vector<PointSource>* sources) {
  AVIARY_CHECK(points.size() == labels.size());
  AVIARY_CHECK(sources == nullptr || sources->size() == points.size());
  const std::vector<std::vector<int>> members = ClusterMembers(labels);
  std::vector<Candidate> out;
  std::vector<double> values;
  for (const auto& m : members) {
    if (m.empty()) continue;
    Candidate c;
    c.n_points = static_cast<int>(m.size());
    if (sources != nullptr) {
      for (int k : m) c.weak_points += (*sources)[k].weak;
    }
    for (int axis = 0; axis < 3; ++axis) {
      values.clear();
      for (int k : m) values.push_back(points[k][axis]);
      std::sort(values.begin(), values.end());
      const std::size_t n = values.size();
      c.position_in_world[axis] = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
      // The central 90% of the points: a few stray pairs at a cloud's edge would otherwise
      // set the size.
      c.extent[axis] = values[(n - 1) * 95 / 100] - values[(n - 1) * 5 / 100];
    }
    out.push_back(c);
  }
  return out;
}

std::unique_ptr<Reconstructor> MakePointcloud(std::vector<Camera> cameras,
                                              const ReconstructOptions& options) {
  return std::make_unique<Pointcloud>(std::move(cameras), options);
}

}  // namespace aviary::reconstruct_internal
