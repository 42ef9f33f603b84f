#include "aviary/sim/render_background.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <tbb/parallel_for.h>

namespace aviary {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// --- Deterministic procedural noise (no std:: distributions: same bytes everywhere) -------

std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double LatticeValue(std::int64_t x, std::int64_t y, std::uint64_t seed) {
  const std::uint64_t h = SplitMix(seed ^ SplitMix(static_cast<std::uint64_t>(x) * 0x9E3779B1u ^
                                                   SplitMix(static_cast<std::uint64_t>(y))));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);  // [0, 1)
}

// Smooth value noise in [-1, 1] with unit lattice spacing.
double ValueNoise(double x, double y, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double u = x - fx, v = y - fy;
  const double su = u * u * (3 - 2 * u), sv = v * v * (3 - 2 * v);
  const double a = LatticeValue(ix, iy, seed), b = LatticeValue(ix + 1, iy, seed);
  const double c = LatticeValue(ix, iy + 1, seed), d = LatticeValue(ix + 1, iy + 1, seed);
  return 2 * ((a + (b - a) * su) * (1 - sv) + (c + (d - c) * su) * sv) - 1;
}

// Fractal noise: octaves from `scale` metres down, each half the size and amplitude.
double Fbm(double x, double y, double scale, int octaves, std::uint64_t seed) {
  double sum = 0, amplitude = 0.5, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * ValueNoise(x / scale, y / scale, seed + 977 * o);
    norm += amplitude;
    scale /= 2;
    amplitude /= 2;
  }
  return sum / norm;
}

// --- Ray casting against the aviary's structures --------------------------------------------

struct Hit {
  double t = kInf;
  Surface surface = Surface::kNone;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  int index = 0;  // which perch/pole/tray
};

void HitCylinder(const Cylinder& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                 Surface surface, int index, Hit* hit) {
  const Eigen::Vector3d ba = c.b - c.a, oc = o - c.a;
  const double baba = ba.dot(ba), bard = ba.dot(d), baoc = ba.dot(oc);
  const double k2 = baba - bard * bard;
  if (k2 <= 1e-12) return;
  const double k1 = baba * oc.dot(d) - baoc * bard;
  const double k0 = baba * oc.dot(oc) - baoc * baoc - c.radius * c.radius * baba;
  const double h = k1 * k1 - k2 * k0;
  if (h < 0) return;
  const double t = (-k1 - std::sqrt(h)) / k2;
  if (t <= 0 || t >= hit->t) return;
  const double y = baoc + t * bard;
  if (y < 0 || y > baba) return;
  hit->t = t;
  hit->surface = surface;
  hit->normal = (oc + t * d - ba * (y / baba)) / c.radius;
  hit->index = index;
}

void HitBox(const AxisBox& box, const Eigen::Vector3d& o, const Eigen::Vector3d& d, int index,
            Hit* hit) {
  double t_near = -kInf, t_far = kInf;
  int axis = -1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (o[i] < box.min[i] || o[i] > box.max[i]) return;
      continue;
    }
    double t0 = (box.min[i] - o[i]) / d[i], t1 = (box.max[i] - o[i]) / d[i];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_near) {
      t_near = t0;
      axis = i;
    }
    t_far = std::min(t_far, t1);
  }
  if (axis < 0 || t_near > t_far || t_near <= 0 || t_near >= hit->t) return;
  hit->t = t_near;
  hit->surface = Surface::kTray;
  hit->normal = Eigen::Vector3d::Zero();
  hit->normal[axis] = d[axis] > 0 ? -1 : 1;
  hit->index = index;
}

// The inside of the aviary's box: the face where the ray leaves it.
void HitShell(const Eigen::Vector3d& size, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
              Hit* hit) {
  static constexpr Surface kLow[3] = {Surface::kWallX0, Surface::kWallY0, Surface::kFloor};
  static constexpr Surface kHigh[3] = {Surface::kWallX1, Surface::kWallY1, Surface::kCeiling};
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) continue;
    const double t = d[i] > 0 ? (size[i] - o[i]) / d[i] : -o[i] / d[i];
    if (t > 0 && t < hit->t) {
      hit->t = t;
      hit->surface = d[i] > 0 ? kHigh[i] : kLow[i];
      hit->normal = Eigen::Vector3d::Zero();
      hit->normal[i] = d[i] > 0 ? -1 : 1;
    }
  }
}

Hit CastRay(const AviaryScene& scene, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  Hit hit;
  HitShell(scene.size, o, d, &hit);
  for (std::size_t i = 0; i < scene.perches.size(); ++i) {
    HitCylinder(scene.perches[i].bar, o, d, Surface::kPerch, static_cast<int>(i), &hit);
  }
  for (std::size_t i = 0; i < scene.poles.size(); ++i) {
    HitCylinder(scene.poles[i], o, d, Surface::kPole, static_cast<int>(i), &hit);
  }
  for (std::size_t i = 0; i < scene.trays.size(); ++i) {
    HitBox(scene.trays[i], o, d, static_cast<int>(i), &hit);
  }
  return hit;
}

// --- Materials ---------------------------------------------------------------------------------

const Eigen::Vector3d kGravel(78, 100, 122);  // BGR: brown-grey dirt and gravel
const Eigen::Vector3d kWood(62, 104, 142);
const Eigen::Vector3d kMetal(118, 120, 122);
const Eigen::Vector3d kWire(150, 150, 148);
const Eigen::Vector3d kRoof(205, 200, 192);
const Eigen::Vector3d kFoodTray(172, 176, 180);
const Eigen::Vector3d kWaterTray(150, 118, 86);
const Eigen::Vector3d kGrass(62, 108, 96);
const Eigen::Vector3d kTrees(48, 78, 64);
const Eigen::Vector3d kSky(236, 218, 200);
const Eigen::Vector3d kBoard(84, 98, 112);  // weathered wooden kickboards along the walls
constexpr double kBoardHeight = 0.4;

// Fraction of a box filter of width `w` centred at `x` covered by wires of width `wire`
// repeating every `spacing` (exact integral of the pulse train).
double WireCoverage(double x, double w, double spacing, double wire) {
  auto cumulative = [&](double u) {
    const double cells = std::floor(u / spacing);
    return cells * wire + std::min(u - cells * spacing, wire);
  };
  w = std::max(w, 1e-6);
  return std::clamp((cumulative(x + w / 2) - cumulative(x - w / 2)) / w, 0.0, 1.0);
}

// What is seen through the mesh: grass outside, a tree line of varying height, the sky.
Eigen::Vector3d Scenery(const AviaryScene& scene, const Eigen::Vector3d& p,
                        const Eigen::Vector3d& d, double contrast, std::uint64_t seed) {
  if (d.z() < -1e-3) {
    const double t = -p.z() / d.z();
    const Eigen::Vector3d g = p + t * d;
    if ((g.head<2>() - scene.size.head<2>() / 2).norm() < 12) {
      const double n = Fbm(g.x(), g.y(), 1.5, 4, seed + 11);
      const double patches = Fbm(g.x(), g.y(), 4.0, 2, seed + 15);
      const Eigen::Vector3d ground = kGrass + std::clamp(patches, 0.0, 1.0) * (kGravel - kGrass);
      return ground * (1 + 0.3 * contrast * n);
    }
  }
  const double azimuth = std::atan2(d.y(), d.x());
  const double elevation = std::atan2(d.z(), d.head<2>().norm());
  const double tree_top =
      0.18 + 0.12 * Fbm(azimuth * 3, 0.0, 0.7, 3, seed + 12);  // radians above horizon
  if (elevation < tree_top) {
    const double n = Fbm(azimuth * 8, elevation * 8, 0.3, 4, seed + 13);
    return kTrees * (1 + 0.45 * contrast * n);
  }
  const double n = Fbm(azimuth * 2, elevation * 2, 0.8, 3, seed + 14);
  return kSky * (1 + 0.05 * contrast * n);
}

Eigen::Vector3d ShadeSample(const AviaryScene& scene, const RenderOptions& opt, const Hit& hit,
                            const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                            const Eigen::Vector3d& to_sun, double footprint_per_t,
                            std::uint64_t seed) {
  const Eigen::Vector3d p = o + hit.t * d;
  const double contrast = opt.textures ? opt.texture_contrast : 0.0;
  const double light = opt.ambient + opt.diffuse * std::max(0.0, hit.normal.dot(to_sun));
  const double wire_light = opt.ambient + 0.5 * opt.diffuse;
  // Box-filter width of this sample on the surface (metres), for the mesh's anti-aliasing.
  const double cos_incidence = std::max(0.05, std::abs(hit.normal.dot(d)));
  const double footprint = hit.t * footprint_per_t / cos_incidence;
  auto mesh = [&](double u, double v, const Eigen::Vector3d& behind) {
    if (!opt.wire_mesh) return behind;
    const double cu = WireCoverage(u, footprint, opt.mesh_spacing_m, opt.mesh_wire_m);
    const double cv = WireCoverage(v, footprint, opt.mesh_spacing_m, opt.mesh_wire_m);
    const double c = opt.mesh_opacity * (cu + cv - cu * cv);
    return Eigen::Vector3d((1 - c) * behind + c * wire_light * kWire);
  };
  switch (hit.surface) {
    case Surface::kFloor: {
      const double coarse = Fbm(p.x(), p.y(), 0.6, 3, seed + 1);
      const double fine = Fbm(p.x(), p.y(), 0.02, 3, seed + 2);
      return light * kGravel * (1 + contrast * (0.12 * coarse + 0.14 * fine));
    }
    case Surface::kCeiling: {
      const double ribs = 0.06 * std::cos(2 * std::numbers::pi * p.x() / 0.12);
      return mesh(p.x(), p.y(), kRoof * (1 + contrast * ribs) * 0.85);
    }
    case Surface::kWallX0:
    case Surface::kWallX1:
    case Surface::kWallY0:
    case Surface::kWallY1: {
      const bool along_x = hit.surface == Surface::kWallY0 || hit.surface == Surface::kWallY1;
      if (p.z() < kBoardHeight) {
        const double u = along_x ? p.x() : p.y();
        const double plank = 0.04 * std::sin(37.0 * std::floor(p.z() / 0.1));
        return light * kBoard * (1 + contrast * (plank + 0.08 * Fbm(u, p.z(), 0.3, 3, seed + 5)));
      }
      const Eigen::Vector3d behind = Scenery(scene, p, d, contrast, seed);
      return mesh(along_x ? p.x() : p.y(), p.z(), behind);
    }
    case Surface::kPerch: {
      const Perch& perch = scene.perches[static_cast<std::size_t>(hit.index)];
      const double along = (p - perch.bar.a).norm();
      const double grain = Fbm(along, hit.index * 3.1, 0.05, 2, seed + 3);
      return light * kWood * (1 + contrast * 0.15 * grain);
    }
    case Surface::kPole:
      return light * kMetal * (1 + contrast * 0.05 * Fbm(p.z(), hit.index, 0.2, 2, seed + 4));
    case Surface::kTray:
      return light * (hit.index % 2 == 0 ? kFoodTray : kWaterTray);
    case Surface::kNone:
      break;
  }
  return Eigen::Vector3d::Zero();
}

}  // namespace

Eigen::Vector3d FloorMeanAlbedo() { return kGravel; }

ViewBackground MakeViewBackground(const Camera& camera, const AviaryScene& scene,
                                  const RenderOptions& options, const Eigen::Vector3d& to_sun,
                                  std::uint64_t seed) {
  ViewBackground view;
  view.width = camera.width();
  view.height = camera.height();
  const std::size_t n = static_cast<std::size_t>(view.width) * view.height;
  view.colour = cv::Mat(view.height, view.width, CV_8UC3, cv::Scalar::all(0));
  view.depth.assign(n, std::numeric_limits<float>::infinity());
  view.surface.assign(n, Surface::kNone);
  view.ray_x.assign(n, std::numeric_limits<float>::quiet_NaN());
  view.ray_y.assign(n, std::numeric_limits<float>::quiet_NaN());
  const Eigen::Vector3d forward = camera.ViewDirectionInWorld();
  const int ss = options.background_supersampling;
  const double footprint_per_t = 1.0 / (camera.intrinsics().fx * ss);
  tbb::parallel_for(0, view.height, [&](int y) {
    auto* row = view.colour.ptr<cv::Vec3b>(y);
    for (int x = 0; x < view.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * view.width + x;
      const auto centre = camera.Unproject(Eigen::Vector2d(x, y));
      if (!centre) continue;
      const Hit hit = CastRay(scene, centre->origin, centre->direction);
      view.surface[i] = hit.surface;
      const double cos_axis = centre->direction.dot(forward);
      view.depth[i] = static_cast<float>(hit.t * cos_axis);
      view.ray_x[i] = static_cast<float>(
          centre->direction.dot(camera.cam_from_world().rotation.row(0)) / cos_axis);
      view.ray_y[i] = static_cast<float>(
          centre->direction.dot(camera.cam_from_world().rotation.row(1)) / cos_axis);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int samples = 0;
      for (int sy = 0; sy < ss; ++sy) {
        for (int sx = 0; sx < ss; ++sx) {
          const Eigen::Vector2d pixel(x + (sx + 0.5) / ss - 0.5, y + (sy + 0.5) / ss - 0.5);
          const auto ray = ss == 1 ? centre : camera.Unproject(pixel);
          if (!ray) continue;
          const Hit h = ss == 1 ? hit : CastRay(scene, ray->origin, ray->direction);
          if (h.surface == Surface::kNone) continue;
          sum += ShadeSample(scene, options, h, ray->origin, ray->direction, to_sun,
                             footprint_per_t, seed);
          ++samples;
        }
      }
      if (samples == 0) continue;
      sum /= samples;
      row[x] = cv::Vec3b(cv::saturate_cast<std::uint8_t>(sum[0]),
                         cv::saturate_cast<std::uint8_t>(sum[1]),
                         cv::saturate_cast<std::uint8_t>(sum[2]));
    }
  });
  return view;
}

}  // namespace aviary
