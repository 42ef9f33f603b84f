// Internal to the reconstruct module: per-camera geometry prepared once (undistortion table,
// world rays) and the active pixels of one view at one frame.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "aviary/detect/masks.h"
#include "aviary/geometry/camera.h"
#include "aviary/geometry/occluders.h"

namespace aviary::reconstruct_internal {

// One camera of the reconstruction, with an undistortion lookup table: every raw pixel's
// undistorted ("ideal") pixel, computed once (Newton per pixel, ~50 ms per 960x600 camera)
// so that the per-frame work is a table read; floats, 8 bytes per pixel (4.6 MB at 960x600,
// 18 MB at 1920x1200). NaN where the pixel cannot be undistorted.
class ViewGeometry {
 public:
  explicit ViewGeometry(const Camera& camera);
  const Camera& camera() const { return *camera_; }
  int width() const { return camera_->width(); }
  int height() const { return camera_->height(); }
  // Ideal pixel of the raw pixel centre (col, row); false where undistortion fails.
  bool Ideal(int col, int row, Eigen::Vector2d* ideal) const;
  // World direction (unit) of the ray through an ideal pixel.
  Eigen::Vector3d RayOfIdeal(const Eigen::Vector2d& ideal) const;
  const Eigen::Vector3d& centre() const { return centre_; }
  double min_focal() const { return min_focal_; }
  // Casts every raw pixel's ray against `occluders` grown by `margin` once (a few ms per
  // occluder at 960x600): the distance from the camera centre at which the ray enters the
  // first, +infinity where it meets none.
  void SetOccluders(const Occluders& occluders, double margin);
  // Whether the sight line from the camera to `point`, which projects onto `raw_pixel`,
  // enters an occluder more than `margin` before the point (false without occluders).
  bool Hidden(const Eigen::Vector2d& raw_pixel, const Eigen::Vector3d& point, double margin) const;
  // Whether the ray of the raw pixel (col, row) meets an occluder, not grown by the margin,
  // at all (false without occluders or outside the image): the occluders' silhouette.
  bool OnOccluder(int col, int row) const;

 private:
  const Camera* camera_;
  Eigen::Matrix3d world_from_ideal_;  // R^T K^-1
  Eigen::Vector3d centre_;
  double min_focal_;
  bool distorted_;
  std::vector<float> lut_;  // 2 per pixel, row-major
  std::vector<float> occluder_distance_;  // per pixel, row-major; empty without occluders
  std::vector<std::uint8_t> on_occluder_;  // per pixel: meets an occluder (not grown)
};

struct ActivePixel {
  Eigen::Vector2d ideal;  // undistorted pixel
  Eigen::Vector3d ray;    // unit world direction
};

struct MaskPixels {
  int begin = 0, end = 0;            // range in ViewPixels::pixels
  Eigen::Vector3d centre_ray;        // unit mean direction of its rays
  double cone_angle = 0;             // largest angle between centre_ray and a pixel's ray
};

// The active pixels of one view at one frame, mask by mask, and the bitmap of raw pixels
// covered by any mask (a subsampled mask's pixel covers its STEP x STEP block).
struct ViewPixels {
  std::vector<ActivePixel> pixels;
  std::vector<MaskPixels> masks;
  // Bitmaps of the raw pixels, 64 to a word (pixel (r, c) is bit c % 64 of word
  // r * words_per_row + c / 64): eight times smaller than bytes, so that the trifocal check's
  // lookups in the other views (every triangulated point, up to six views) stay in the cache
  // (byte maps of 8 views at 960x600 are 4.6 MB together; docs/reconstruct.md "Speed").
  int words_per_row = 0;
  std::vector<std::uint64_t> active;
  // With a margin m > 0: the pixels within m (Chebyshev distance) of an active pixel, for the
  // veto rule (a point that falls just beside a mask, where a perch cuts the bird, abstains).
  std::vector<std::uint64_t> near;
  // With occluder_share in (0, 1] and occluders set on the view: a CNN mask with at least
  // that share of its pixels on the occluders' silhouette is left out (its MaskPixels is
  // empty and its pixels inactive): the network's perches, poles' feet and trays.
  void Fill(const ViewGeometry& view, const std::vector<InstanceMask>& masks, int margin = 0,
            double occluder_share = 0);
  int dropped_on_occluders = 0;  // CNN masks left out by the last Fill
  bool IsActive(const ViewGeometry& view, const Eigen::Vector2d& raw_pixel) const;
  bool IsNear(const ViewGeometry& view, const Eigen::Vector2d& raw_pixel) const;
};

}  // namespace aviary::reconstruct_internal
