// The stereo baseline (after Ling et al. 2018; docs/reconstruct.md): one centroid per mask,
// matched across views by epipolar distance and a third-view check, triangulated over all
// the views of the match.
#include <algorithm>
#include <cmath>
#include <tuple>

#include "aviary/geometry/epipolar.h"
#include "aviary/geometry/triangulation.h"
#include "aviary/reconstruct/methods.h"
#include "aviary/util/error.h"

namespace aviary::reconstruct_internal {
namespace {

struct Centroid {
  Eigen::Vector2d raw;    // distorted pixel
  Eigen::Vector2d ideal;  // undistorted
  bool ok = false;
};

Centroid CentroidOf(const Camera& camera, const InstanceMask& mask) {
  const int step = std::max(1, mask.step);
  double sx = 0, sy = 0, n = 0;
  for (const MaskRun& run : mask.runs) {
    const double len = run.col_end - run.col_begin;
    // Each kept pixel stands for a step x step block whose centre is (step - 1) / 2 away.
    sx += len * (0.5 * (run.col_begin + run.col_end - 1) + 0.5 * (step - 1));
    sy += len * (run.row + 0.5 * (step - 1));
    n += len;
  }
  Centroid c;
  if (n == 0) return c;
  c.raw = {sx / n, sy / n};
  const auto ideal = camera.UndistortPixel(c.raw);
  if (!ideal) return c;
  c.ideal = *ideal;
  c.ok = true;
  return c;
}

double LineDistance(const Eigen::Matrix3d& f, const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  const Eigen::Vector3d l = EpipolarLine(f, from);
  return std::abs(l.x() * to.x() + l.y() * to.y() + l.z());
}

class Stereo : public Reconstructor {
 public:
  Stereo(std::vector<Camera> cameras, const ReconstructOptions& options)
      : cameras_(std::move(cameras)), options_(options), volume_(options) {
    const std::size_t n = cameras_.size();
    f_.assign(n * n, Eigen::Matrix3d::Zero());
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        if (i != j) f_[i * n + j] = FundamentalMatrix(cameras_[i], cameras_[j]);
      }
    }
  }

  std::optional<CandidateFrame> Push(const DetectionFrame& frame) override {
    AVIARY_CHECK(frame.views.size() == cameras_.size());
    AVIARY_CHECK(frame.frame.value() > last_frame_);
    last_frame_ = frame.frame.value();
    const int n = static_cast<int>(cameras_.size());
    std::vector<std::vector<Centroid>> centroids(n);
    for (int v = 0; v < n; ++v) {
      for (const InstanceMask& m : frame.views[v]) centroids[v].push_back(CentroidOf(cameras_[v], m));
    }
    struct Match {
      std::vector<std::pair<int, int>> members;  // (view, mask)
      Eigen::Vector3d point;
      double rms = 0;
    };
    std::vector<Match> matches;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const Eigen::Matrix3d& fij = f_[i * n + j];
        const Eigen::Matrix3d& fji = f_[j * n + i];
        for (int a = 0; a < static_cast<int>(centroids[i].size()); ++a) {
          const Centroid& ca = centroids[i][a];
          if (!ca.ok) continue;
          for (int b = 0; b < static_cast<int>(centroids[j].size()); ++b) {
            const Centroid& cb = centroids[j][b];
            if (!cb.ok) continue;
            const double d = 0.5 * (LineDistance(fij, ca.ideal, cb.ideal) +
                                    LineDistance(fji, cb.ideal, ca.ideal));
            if (d > options_.stereo_eps_epi) continue;
            const auto two = TriangulateDlt(cameras_[i], ca.raw, cameras_[j], cb.raw);
            if (!two.ok() || !volume_.Contains(two.point_in_world)) continue;
            Match m;
            m.members = {{i, a}, {j, b}};
            int confirming = 0;
            for (int k = 0; k < n; ++k) {
              if (k == i || k == j || !cameras_[k].Sees(two.point_in_world)) continue;
              const auto pixel = cameras_[k].Project(two.point_in_world);
              if (!pixel) continue;
              int best = -1;
              double best_d = options_.stereo_max_reprojection;
              for (int c = 0; c < static_cast<int>(centroids[k].size()); ++c) {
                if (!centroids[k][c].ok) continue;
                const double dk = (centroids[k][c].raw - *pixel).norm();
                if (dk <= best_d) {
                  best_d = dk;
                  best = c;
                }
              }
              if (best >= 0) {
                m.members.emplace_back(k, best);
                ++confirming;
              }
            }
            if (confirming < options_.min_confirming_views) continue;
            std::vector<TriangulationView> views;
            for (const auto& [v, c] : m.members) views.push_back({&cameras_[v], centroids[v][c].raw});
            const auto all = TriangulateDlt(views);
            if (!all.ok() || !volume_.Contains(all.point_in_world)) continue;
            m.point = all.point_in_world;
            m.rms = all.rms_reprojection_error;
            std::sort(m.members.begin(), m.members.end());
            matches.push_back(std::move(m));
          }
        }
      }
    }
    // Most views first, then smallest reprojection error; ties by members: deterministic.
    std::sort(matches.begin(), matches.end(), [](const Match& x, const Match& y) {
      return std::make_tuple(-static_cast<int>(x.members.size()), x.rms, x.members) <
             std::make_tuple(-static_cast<int>(y.members.size()), y.rms, y.members);
    });
    std::vector<std::vector<char>> used(n);
    for (int v = 0; v < n; ++v) used[v].assign(centroids[v].size(), 0);
    CandidateFrame out;
    out.frame = frame.frame;
    for (const Match& m : matches) {
      if (std::any_of(m.members.begin(), m.members.end(),
                      [&](const auto& vc) { return used[vc.first][vc.second] != 0; })) {
        continue;
      }
      for (const auto& [v, c] : m.members) used[v][c] = 1;
      Candidate c;
      c.position_in_world = m.point;
      c.n_points = static_cast<int>(m.members.size());
      out.candidates.push_back(c);  // extent 0: a centroid has no size (docs/reconstruct.md)
    }
    return out;
  }

  std::vector<CandidateFrame> Flush() override {
    last_frame_ = -1;
    return {};
  }

 private:
  std::vector<Camera> cameras_;
  ReconstructOptions options_;
  GrownVolume volume_;
  std::vector<Eigen::Matrix3d> f_;
  long long last_frame_ = -1;
};

}  // namespace

std::unique_ptr<Reconstructor> MakeStereo(std::vector<Camera> cameras,
                                          const ReconstructOptions& options) {
  return std::make_unique<Stereo>(std::move(cameras), options);
}

}  // namespace aviary::reconstruct_internal
