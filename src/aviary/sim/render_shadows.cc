#include "aviary/sim/render_shadows.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <opencv2/imgproc.hpp>

namespace aviary {
namespace {

// Orthonormal basis of a plane with unit normal n.
void PlaneBasis(const Eigen::Vector3d& n, Eigen::Vector3d* u, Eigen::Vector3d* v) {
  const Eigen::Vector3d helper =
      std::abs(n.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  *u = n.cross(helper).normalized();
  *v = n.cross(*u);
}

// Clips a world polygon to z > near in the camera and returns its pixels (with distortion).
std::vector<cv::Point2f> ProjectPolygon(const Camera& camera,
                                        const std::vector<Eigen::Vector3d>& world) {
  constexpr double kNear = 0.02;
  std::vector<Eigen::Vector3d> in, out;
  for (const auto& p : world) in.push_back(camera.cam_from_world() * p);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3d& a = in[i];
    const Eigen::Vector3d& b = in[(i + 1) % in.size()];
    const bool a_in = a.z() > kNear, b_in = b.z() > kNear;
    if (a_in) out.push_back(a);
    if (a_in != b_in) out.push_back(a + (b - a) * ((kNear - a.z()) / (b.z() - a.z())));
  }
  std::vector<cv::Point2f> pixels;
  const float limit = 4.0f * std::max(camera.width(), camera.height());
  for (const auto& p : out) {
    const Eigen::Vector2d px = camera.PixelFromNormalized(Eigen::Vector2d(p.x(), p.y()) / p.z());
    pixels.emplace_back(std::clamp(static_cast<float>(px.x()), -limit, limit),
                        std::clamp(static_cast<float>(px.y()), -limit, limit));
  }
  return pixels;
}

// Fills a (nearly) convex polygon into `mask` where the view sees `surface`; grows `dirty`.
void FillPolygon(const std::vector<cv::Point2f>& polygon, const ViewBackground& view,
                 Surface surface, cv::Mat* mask, cv::Rect* dirty) {
  if (polygon.size() < 3) return;
  float ymin = polygon[0].y, ymax = polygon[0].y;
  for (const auto& p : polygon) {
    ymin = std::min(ymin, p.y);
    ymax = std::max(ymax, p.y);
  }
  const int y0 = std::max(0, static_cast<int>(std::ceil(ymin)));
  const int y1 = std::min(view.height - 1, static_cast<int>(std::floor(ymax)));
  for (int y = y0; y <= y1; ++y) {
    float xmin = 1e30f, xmax = -1e30f;
    for (std::size_t i = 0; i < polygon.size(); ++i) {
      const cv::Point2f& a = polygon[i];
      const cv::Point2f& b = polygon[(i + 1) % polygon.size()];
      if ((a.y <= y && b.y >= y) || (b.y <= y && a.y >= y)) {
        const float x =
            a.y == b.y ? std::min(a.x, b.x) : a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y);
        const float x2 = a.y == b.y ? std::max(a.x, b.x) : x;
        xmin = std::min(xmin, x);
        xmax = std::max(xmax, x2);
      }
    }
    const int x0 = std::max(0, static_cast<int>(std::ceil(xmin)));
    const int x1 = std::min(view.width - 1, static_cast<int>(std::floor(xmax)));
    if (x1 < x0) continue;
    auto* row = mask->ptr<std::uint8_t>(y);
    const Surface* seen = view.surface.data() + static_cast<std::size_t>(y) * view.width;
    for (int x = x0; x <= x1; ++x) {
      if (seen[x] == surface) row[x] = 255;
    }
    *dirty |= cv::Rect(x0, y, x1 - x0 + 1, 1);
  }
}

// Shadow of segment a-b (a cylinder of `radius`) on `plane`: quads of pieces at most
// `piece` long, so that distortion and the camera's near plane are handled per piece.
void CylinderShadow(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                    const ShadowPlane& plane, const Eigen::Vector3d& light, double piece,
                    std::vector<std::vector<Eigen::Vector3d>>* quads) {
  const double nd = plane.normal.dot(light);
  if (std::abs(nd) < 1e-9) return;
  auto along_light = [&](const Eigen::Vector3d& p) {
    return (plane.offset - plane.normal.dot(p)) / nd;
  };
  Eigen::Vector3d side = (b - a).cross(light);
  if (side.norm() < 1e-9) return;  // the segment points along the light: a dot, ignored
  side = side.normalized() * radius;
  side -= (plane.normal.dot(side) / nd) * light;  // onto the plane along the light
  const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / piece)));
  for (int k = 0; k < pieces; ++k) {
    Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / pieces);
    Eigen::Vector3d q = a + (b - a) * (static_cast<double>(k + 1) / pieces);
    double tp = along_light(p), tq = along_light(q);
    if (tp <= 0 && tq <= 0) continue;
    // Keep the part in front of the plane (the part beyond it casts nothing on it).
    if (tp < 0) p += (q - p) * (-tp / (tq - tp)), tp = 0;
    if (tq < 0) q += (p - q) * (-tq / (tp - tq)), tq = 0;
    const Eigen::Vector3d ps = p + tp * light, qs = q + tq * light;
    quads->push_back({ps + side, qs + side, qs - side, ps - side});
  }
}

}  // namespace

std::vector<ShadowPlane> ShadowPlanes(const AviaryScene& scene) {
  return {{Eigen::Vector3d::UnitZ(), 0.0, Surface::kFloor},
          {Eigen::Vector3d::UnitX(), 0.0, Surface::kWallX0},
          {Eigen::Vector3d::UnitX(), scene.size.x(), Surface::kWallX1},
          {Eigen::Vector3d::UnitY(), 0.0, Surface::kWallY0},
          {Eigen::Vector3d::UnitY(), scene.size.y(), Surface::kWallY1}};
}

std::vector<Eigen::Vector3d> EllipsoidShadow(const Ellipsoid& caster, const ShadowPlane& plane,
                                             const Eigen::Vector3d& light, int points) {
  const double nd = plane.normal.dot(light);
  if (std::abs(nd) < 1e-9) return {};
  const double t0 = (plane.offset - plane.normal.dot(caster.centre)) / nd;
  if (t0 <= 0) return {};
  // The ellipsoid is {y : y^T Q y <= 1} about its centre. Lines y + s*light that meet it are
  // those with y^T P y <= 1, P = Q - (Q l)(Q l)^T / (l^T Q l); on the plane through the
  // centre's shadow, y = t0 * light + U w and P light = 0 leave w^T (U^T P U) w <= 1.
  const Eigen::Matrix3d m = caster.axes.inverse();
  const Eigen::Matrix3d q = m.transpose() * m;
  const Eigen::Vector3d ql = q * light;
  const Eigen::Matrix3d p = q - ql * ql.transpose() / light.dot(ql);
  Eigen::Vector3d eu, ev;
  PlaneBasis(plane.normal, &eu, &ev);
  Eigen::Matrix<double, 3, 2> basis;
  basis << eu, ev;
  const Eigen::Matrix2d b = basis.transpose() * p * basis;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(b);
  const Eigen::Vector2d lambda = eig.eigenvalues();
  if (!(lambda.minCoeff() > 1e-12)) return {};
  const Eigen::Vector3d centre = caster.centre + t0 * light;
  std::vector<Eigen::Vector3d> outline;
  for (int k = 0; k < points; ++k) {
    const double phi = 2 * std::numbers::pi * k / points;
    const Eigen::Vector2d w =
        eig.eigenvectors() *
        Eigen::Vector2d(std::cos(phi) / std::sqrt(lambda[0]), std::sin(phi) / std::sqrt(lambda[1]));
    outline.push_back(centre + basis * w);
  }
  return outline;
}

void DrawShadows(const Camera& camera, const ViewBackground& view, const AviaryScene& scene,
                 const std::vector<Ellipsoid>& casters, const Eigen::Vector3d& light,
                 const RenderOptions& options, cv::Mat* mask, cv::Mat* image) {
  cv::Rect dirty;
  for (const ShadowPlane& plane : ShadowPlanes(scene)) {
    // Sunlight travels downwards: a plane receives only if the light moves towards it.
    if (plane.surface != Surface::kFloor &&
        !((plane.offset == 0) == (plane.normal.dot(light) < 0))) {
      continue;
    }
    for (const Ellipsoid& caster : casters) {
      if (!caster.casts_shadow) continue;
      const auto outline = EllipsoidShadow(caster, plane, light);
      if (!outline.empty())
        FillPolygon(ProjectPolygon(camera, outline), view, plane.surface, mask, &dirty);
    }
    if (!options.structure_shadows) continue;
    std::vector<std::vector<Eigen::Vector3d>> quads;
    for (const Perch& perch : scene.perches) {
      CylinderShadow(perch.bar.a, perch.bar.b, perch.bar.radius, plane, light, 0.3, &quads);
    }
    for (const Cylinder& pole : scene.poles) {
      CylinderShadow(pole.a, pole.b, pole.radius, plane, light, 0.3, &quads);
    }
    for (const auto& quad : quads) {
      FillPolygon(ProjectPolygon(camera, quad), view, plane.surface, mask, &dirty);
    }
  }
  if (dirty.empty()) return;
  const int soft = options.shadow_softness_px;
  cv::Rect region = dirty;
  if (soft > 1) {
    region =
        cv::Rect(dirty.x - soft, dirty.y - soft, dirty.width + 2 * soft, dirty.height + 2 * soft) &
        cv::Rect(0, 0, view.width, view.height);
    cv::Mat roi = (*mask)(region);
    cv::blur(roi, roi, cv::Size(soft, soft), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  }
  // Fixed-point darkening: 256 * strength of the light removed at full shadow.
  const int strength = static_cast<int>(std::lround(options.shadow_strength * 256));
  for (int y = region.y; y < region.y + region.height; ++y) {
    auto* m = mask->ptr<std::uint8_t>(y);
    auto* row = image->ptr<std::uint8_t>(y);
    for (int x = region.x; x < region.x + region.width; ++x) {
      if (m[x] == 0) continue;
      const int keep = 65536 - strength * m[x];
      for (int k = 0; k < 3; ++k)
        row[3 * x + k] = static_cast<std::uint8_t>((row[3 * x + k] * keep) >> 16);
      m[x] = 0;
    }
  }
}

}  // namespace aviary
