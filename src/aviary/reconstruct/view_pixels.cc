#include "aviary/reconstruct/view_pixels.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>
#include <tbb/parallel_for.h>

#include "aviary/detect/binary_morphology.h"
#include "aviary/util/error.h"

namespace aviary::reconstruct_internal {

ViewGeometry::ViewGeometry(const Camera& camera)
    : camera_(&camera),
      world_from_ideal_(camera.cam_from_world().rotation.transpose() *
                        camera.intrinsics().K().inverse()),
      centre_(camera.CentreInWorld()),
      min_focal_(std::min(camera.intrinsics().fx, camera.intrinsics().fy)),
      distorted_(camera.intrinsics().HasDistortion()) {
  if (!distorted_) return;
  const int w = camera.width(), h = camera.height();
  lut_.resize(static_cast<std::size_t>(w) * h * 2);
  tbb::parallel_for(0, h, [&](int row) {
    for (int col = 0; col < w; ++col) {
      const auto ideal = camera.UndistortPixel(Eigen::Vector2d(col, row));
      float* out = &lut_[(static_cast<std::size_t>(row) * w + col) * 2];
      out[0] = ideal ? static_cast<float>(ideal->x()) : std::numeric_limits<float>::quiet_NaN();
      out[1] = ideal ? static_cast<float>(ideal->y()) : std::numeric_limits<float>::quiet_NaN();
    }
  });
}

bool ViewGeometry::Ideal(int col, int row, Eigen::Vector2d* ideal) const {
  if (!distorted_) {
    *ideal = {col, row};
    return true;
  }
  const float* v = &lut_[(static_cast<std::size_t>(row) * width() + col) * 2];
  if (std::isnan(v[0])) return false;
  *ideal = {v[0], v[1]};
  return true;
}

Eigen::Vector3d ViewGeometry::RayOfIdeal(const Eigen::Vector2d& ideal) const {
  return (world_from_ideal_ * Eigen::Vector3d(ideal.x(), ideal.y(), 1)).normalized();
}

void ViewGeometry::SetOccluders(const Occluders& occluders, double margin) {
  occluder_distance_.clear();
  on_occluder_.clear();
  if (occluders.empty()) return;
  const int w = width(), h = height();
  occluder_distance_.assign(static_cast<std::size_t>(w) * h,
                            std::numeric_limits<float>::infinity());
  on_occluder_.assign(static_cast<std::size_t>(w) * h, 0);
  tbb::parallel_for(0, h, [&](int row) {
    for (int col = 0; col < w; ++col) {
      Eigen::Vector2d ideal;
      if (!Ideal(col, row, &ideal)) continue;
      const Eigen::Vector3d ray = RayOfIdeal(ideal);
      const double t = FirstOccluderHit(occluders, centre_, ray, margin);
      occluder_distance_[static_cast<std::size_t>(row) * w + col] = static_cast<float>(t);
      // The silhouette is of the occluders as they are: grown by the margin, a perch's
      // would cover the lower half of a bird sitting on it.
      on_occluder_[static_cast<std::size_t>(row) * w + col] =
          std::isfinite(t) &&
          (margin == 0 || std::isfinite(FirstOccluderHit(occluders, centre_, ray, 0)));
    }
  });
}

bool ViewGeometry::Hidden(const Eigen::Vector2d& raw_pixel, const Eigen::Vector3d& point,
                          double margin) const {
  if (occluder_distance_.empty()) return false;
  const int col = static_cast<int>(std::lround(raw_pixel.x()));
  const int row = static_cast<int>(std::lround(raw_pixel.y()));
  if (col < 0 || row < 0 || col >= width() || row >= height()) return false;
  const double d = occluder_distance_[static_cast<std::size_t>(row) * width() + col];
  return d + margin < (point - centre_).norm();
}

bool ViewGeometry::OnOccluder(int col, int row) const {
  if (on_occluder_.empty() || col < 0 || row < 0 || col >= width() || row >= height()) {
    return false;
  }
  return on_occluder_[static_cast<std::size_t>(row) * width() + col] != 0;
}

namespace {

// The share of a mask's pixels (its blocks' corner pixels, for a subsampled one) on the
// occluders' silhouette.
double OccluderShare(const ViewGeometry& view, const InstanceMask& mask) {
  const int step = std::max(1, mask.step);
  long on = 0, all = 0;
  for (const MaskRun& run : mask.runs) {
    for (int col = run.col_begin; col < run.col_end; col += step) {
      on += view.OnOccluder(col, run.row);
      ++all;
    }
  }
  return all > 0 ? double(on) / double(all) : 0.0;
}

}  // namespace

void ViewPixels::Fill(const ViewGeometry& view, const std::vector<InstanceMask>& in, int margin,
                      double occluder_share) {
  dropped_on_occluders = 0;
  std::vector<char> left_out(in.size(), 0);
  if (occluder_share > 0) {
    for (std::size_t k = 0; k < in.size(); ++k) {
      if (in[k].source != InstanceMask::kCnn) continue;
      left_out[k] = OccluderShare(view, in[k]) >= occluder_share;
      dropped_on_occluders += left_out[k];
    }
  }
  const int w = view.width(), h = view.height();
  words_per_row = (w + 63) / 64;
  const std::size_t words = static_cast<std::size_t>(words_per_row) * h;
  active.assign(words, 0);
  if (margin > 0) {
    // Each run's block grown by the margin on every side: a square dilation of the active
    // pixels, run by run (a few hundred runs per view instead of a pass over the image).
    near.assign(words, 0);
    for (std::size_t k = 0; k < in.size(); ++k) {
      if (left_out[k]) continue;
      const InstanceMask& mask = in[k];
      const int step = std::max(1, mask.step);
      for (const MaskRun& run : mask.runs) {
        const int c0 = std::max(0, run.col_begin - margin);
        const int c1 = std::min(w, run.col_end - 1 + step + margin);
        if (c1 <= c0) continue;
        for (int r = std::max(0, run.row - margin); r < std::min(h, run.row + step + margin); ++r) {
          SetBits(&near[static_cast<std::size_t>(r) * words_per_row], c0, c1);
        }
      }
    }
  } else {
    near.clear();
  }
  pixels.clear();
  masks.clear();
  for (std::size_t k = 0; k < in.size(); ++k) {
    const InstanceMask& mask = in[k];
    MaskPixels m;
    m.begin = static_cast<int>(pixels.size());
    if (left_out[k]) {
      m.end = m.begin;
      masks.push_back(m);
      continue;
    }
    const int step = std::max(1, mask.step);
    for (const MaskRun& run : mask.runs) {
      // Each kept pixel's step x step block is active: the run's columns to the last block's
      // end, on the block's rows.
      for (int r = run.row; r < std::min(h, run.row + step); ++r) {
        SetBits(&active[static_cast<std::size_t>(r) * words_per_row], run.col_begin,
                std::min(w, run.col_end - 1 + step));
      }
      for (int col = run.col_begin; col < run.col_end; ++col) {
        // The pixel itself stands at its block's centre.
        ActivePixel p;
        if (step == 1) {
          if (!view.Ideal(col, run.row, &p.ideal)) continue;
        } else {
          const auto ideal = view.camera().UndistortPixel(
              Eigen::Vector2d(col + 0.5 * (step - 1), run.row + 0.5 * (step - 1)));
          if (!ideal) continue;
          p.ideal = *ideal;
        }
        p.ray = view.RayOfIdeal(p.ideal);
        pixels.push_back(p);
      }
    }
    m.end = static_cast<int>(pixels.size());
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int i = m.begin; i < m.end; ++i) sum += pixels[i].ray;
    if (m.end > m.begin) {
      m.centre_ray = sum.normalized();
      double min_cos = 1;
      for (int i = m.begin; i < m.end; ++i) min_cos = std::min(min_cos, m.centre_ray.dot(pixels[i].ray));
      m.cone_angle = std::acos(std::clamp(min_cos, -1.0, 1.0)) + 1e-9;
    }
    masks.push_back(m);
  }
}

namespace {

// The bitmap's value at the raw pixel nearest `raw`; false outside the image (or no bitmap).
bool At(const std::vector<std::uint64_t>& bitmap, int words_per_row, const ViewGeometry& view,
        const Eigen::Vector2d& raw) {
  if (bitmap.empty()) return false;
  const int col = static_cast<int>(std::lround(raw.x())), row = static_cast<int>(std::lround(raw.y()));
  if (col < 0 || row < 0 || col >= view.width() || row >= view.height()) return false;
  return bitmap[static_cast<std::size_t>(row) * words_per_row + (col >> 6)] >> (col & 63) & 1;
}

}  // namespace

bool ViewPixels::IsNear(const ViewGeometry& view, const Eigen::Vector2d& raw) const {
  return At(near, words_per_row, view, raw);
}

bool ViewPixels::IsActive(const ViewGeometry& view, const Eigen::Vector2d& raw) const {
  return At(active, words_per_row, view, raw);
}

}  // namespace aviary::reconstruct_internal
