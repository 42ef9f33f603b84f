#include "aviary/sim/render_birds.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/LU>

#include "aviary/util/error.h"

namespace aviary {
namespace {

constexpr float kInfF = std::numeric_limits<float>::infinity();

// Male cowbirds: black bodies, dark brown heads. Females: grey-brown, lighter breasts.
const Eigen::Vector3d kMaleBody(22, 22, 26);
const Eigen::Vector3d kMaleHead(28, 40, 56);
const Eigen::Vector3d kFemaleBrown(42, 68, 98);
const Eigen::Vector3d kBeak(40, 44, 48);

std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double Uniform(std::uint64_t h) { return static_cast<double>(h >> 11) / 9007199254740992.0; }

// A part prepared for ray casting in one camera's frame.
struct PreparedPart {
  Eigen::Matrix3f m;   // camera-frame point -> unit-sphere coordinates (inverse of the axes)
  Eigen::Vector3f u0;  // the camera centre in unit-sphere coordinates
  Eigen::Vector3f albedo, underside;
  float gloss = 0;
  cv::Rect box;
};

PreparedPart Prepare(const Camera& camera, const Ellipsoid& part, const cv::Rect& box) {
  const Rigid3& cam_from_world = camera.cam_from_world();
  const Eigen::Vector3d centre = cam_from_world * part.centre;
  const Eigen::Matrix3d m = (cam_from_world.rotation * part.axes).inverse();
  PreparedPart p;
  p.m = m.cast<float>();
  p.u0 = (-m * centre).cast<float>();
  p.albedo = part.albedo.cast<float>();
  p.underside = part.underside.cast<float>();
  p.gloss = static_cast<float>(part.gloss);
  p.box = box;
  return p;
}

cv::Rect PartBox(const Camera& camera, const Ellipsoid& part) {
  const cv::Rect image(0, 0, camera.width(), camera.height());
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d u((corner & 1) ? 1 : -1, (corner & 2) ? 1 : -1, (corner & 4) ? 1 : -1);
    const Eigen::Vector3d p = part.centre + part.axes * u;
    if (camera.Depth(p) < 0.01) {
      // Straddles the camera plane: only the full image is a safe bound.
      return camera.Depth(part.centre) > 0 ? image : cv::Rect();
    }
    const Eigen::Vector2d px = *camera.Project(p);
    x0 = std::min(x0, px.x());
    y0 = std::min(y0, px.y());
    x1 = std::max(x1, px.x());
    y1 = std::max(y1, px.y());
  }
  // Distortion bends the silhouette beyond the corners' hull by a little: pad.
  const double pad = 2.0;
  x0 = std::max(x0 - pad, -1.0);
  y0 = std::max(y0 - pad, -1.0);
  x1 = std::min(x1 + pad, static_cast<double>(camera.width()));
  y1 = std::min(y1 + pad, static_cast<double>(camera.height()));
  if (x1 <= x0 || y1 <= y0) return {};
  const int ix0 = static_cast<int>(std::floor(x0)), iy0 = static_cast<int>(std::floor(y0));
  const int ix1 = static_cast<int>(std::ceil(x1)), iy1 = static_cast<int>(std::ceil(y1));
  return cv::Rect(ix0, iy0, ix1 - ix0 + 1, iy1 - iy0 + 1) & image;
}

// Ray-casts `part` at pixel i (ray (x, y, 1)); returns the z-depth of the hit (or +inf) and
// its shaded colour.
inline float CastPart(const PreparedPart& part, const BirdLighting& light, float x, float y,
                      float* bgr) {
  const Eigen::Vector3f d = part.m.col(0) * x + part.m.col(1) * y + part.m.col(2);
  const float a = d.squaredNorm(), b = part.u0.dot(d), c = part.u0.squaredNorm() - 1.0f;
  const float disc = b * b - a * c;
  if (disc < 0) return kInfF;
  const float t = (-b - std::sqrt(disc)) / a;
  if (t <= 0) return kInfF;
  const Eigen::Vector3f u = part.u0 + t * d;
  const Eigen::Vector3f n = (part.m.transpose() * u).normalized();
  const float down = std::clamp(-n.dot(light.up) * 1.6f, 0.0f, 1.0f);
  const Eigen::Vector3f albedo = part.albedo + down * (part.underside - part.albedo);
  const float lambert = light.ambient + light.diffuse * std::max(0.0f, n.dot(light.to_sun));
  float specular = 0;
  if (part.gloss > 0) {
    const Eigen::Vector3f view = -Eigen::Vector3f(x, y, 1).normalized();
    const float h = std::max(0.0f, n.dot((view + light.to_sun).normalized()));
    const float h2 = h * h, h4 = h2 * h2, h8 = h4 * h4;
    specular = part.gloss * 255.0f * h8 * h8;
  }
  for (int k = 0; k < 3; ++k) bgr[k] = albedo[k] * lambert + specular;
  return t;
}

}  // namespace

Eigen::Vector3d BandAlbedo(const std::string& colour) {
  if (colour == "blue") return {200, 90, 30};
  if (colour == "teal") return {150, 140, 20};
  if (colour == "green") return {50, 170, 40};
  if (colour == "pink") return {190, 130, 245};
  if (colour == "red") return {40, 35, 215};
  if (colour == "yellow") return {35, 215, 235};
  ThrowInput("band colour '{}' is not one of blue, teal, green, pink, red, yellow", colour);
}

BirdLook MakeBirdLook(const BirdIdentity& bird, const RenderOptions& options, std::uint64_t seed) {
  BirdLook look;
  look.body_length = bird.body_length;
  const std::uint64_t h = Mix(seed ^ Mix(static_cast<std::uint64_t>(bird.id.value()) + 17));
  const double jitter = 1 + options.colour_jitter * (2 * Uniform(h) - 1);
  look.wing_phase = 2 * std::numbers::pi * Uniform(Mix(h));
  if (bird.sex == Sex::kMale) {
    look.body = kMaleBody * jitter;
    look.belly = look.body;
    look.head = kMaleHead * jitter;
    look.tail = kMaleBody * 0.9 * jitter;
    look.gloss = 0.18;
  } else {
    const Eigen::Vector3d floor = FloorMeanAlbedo();
    const double c = options.camouflage_females ? options.female_contrast : 1.0;
    look.body = (floor + c * (kFemaleBrown - floor)) * jitter;
    // Lighter grey-brown breast.
    look.belly = look.body * 0.7 + Eigen::Vector3d(0.42 * 120, 0.42 * 125, 0.42 * 130);
    look.head = look.body * 1.05;
    look.tail = look.body * 0.85;
    look.gloss = 0;
  }
  look.wing = look.body * 0.9;
  look.beak = kBeak;
  look.left_band = BandAlbedo(bird.left_band);
  look.right_band = BandAlbedo(bird.right_band);
  return look;
}

std::vector<Ellipsoid> BirdParts(const BirdPose& pose, const BirdLook& look,
                                 const RenderOptions& options, double time_s) {
  const Eigen::Vector3d axis = pose.head - pose.tail;
  const double length = axis.norm();
  AVIARY_CHECK(length > 1e-6);
  const Eigen::Vector3d forward = axis / length;
  // Up: world z made perpendicular to the body axis (x for a bird pointing straight up).
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - forward.z() * forward;
  if (up.norm() < 1e-3) up = Eigen::Vector3d::UnitX() - forward.x() * forward;
  up.normalize();
  const Eigen::Vector3d left = up.cross(forward);
  const double bl = look.body_length;
  auto part = [&](const Eigen::Vector3d& centre, const Eigen::Vector3d& f, double sf,
                  const Eigen::Vector3d& l, double sl, const Eigen::Vector3d& u, double su,
                  const Eigen::Vector3d& albedo, const Eigen::Vector3d& underside) {
    Ellipsoid e;
    e.centre = centre;
    e.axes.col(0) = f * sf;
    e.axes.col(1) = l * sl;
    e.axes.col(2) = u * su;
    e.albedo = albedo;
    e.underside = underside;
    e.gloss = look.gloss;
    return e;
  };
  std::vector<Ellipsoid> parts;
  parts.reserve(8);
  const Eigen::Vector3d at_body = pose.tail + 0.58 * length * forward;
  parts.push_back(
      part(at_body, forward, 0.30 * bl, left, 0.15 * bl, up, 0.16 * bl, look.body, look.belly));
  parts.push_back(
      part(pose.head, forward, 0.10 * bl, left, 0.095 * bl, up, 0.10 * bl, look.head, look.head));
  parts.push_back(part(pose.head + 0.11 * bl * forward - 0.01 * bl * up, forward, 0.055 * bl, left,
                       0.028 * bl, up, 0.028 * bl, look.beak, look.beak));
  parts.back().casts_shadow = false;
  parts.push_back(part(pose.tail + 0.18 * length * forward + 0.02 * bl * up, forward, 0.19 * bl,
                       left, 0.07 * bl, up, 0.02 * bl, look.tail, look.tail));
  if (options.wings && pose.state == BirdState::kFlying) {
    const double angle =
        1.1 * std::sin(2 * std::numbers::pi * options.wingbeat_hz * time_s + look.wing_phase);
    for (const double side : {1.0, -1.0}) {
      const Eigen::Vector3d span = std::cos(angle) * side * left + std::sin(angle) * up;
      const Eigen::Vector3d shoulder = pose.tail + 0.66 * length * forward + 0.05 * bl * up;
      parts.push_back(part(shoulder + 0.24 * bl * span, forward, 0.09 * bl, span, 0.25 * bl,
                           span.cross(forward).normalized(), 0.012 * bl, look.wing,
                           look.wing * 1.1));
    }
  }
  if (options.leg_bands) {
    const double r = options.band_radius_m;
    for (const double side : {1.0, -1.0}) {
      // Tucked under the belly: seen from below and from the side, hidden from above.
      const Eigen::Vector3d at = at_body - (0.16 * bl + 0.8 * r) * up + side * 0.03 * bl * left;
      Ellipsoid band =
          part(at, forward, r, left, r, up, 1.4 * r, side > 0 ? look.left_band : look.right_band,
               side > 0 ? look.left_band : look.right_band);
      band.gloss = 0;
      band.casts_shadow = false;
      parts.push_back(band);
    }
  }
  return parts;
}

cv::Rect PartsBox(const Camera& camera, const std::vector<Ellipsoid>& parts) {
  cv::Rect box;
  for (const auto& part : parts) {
    const cv::Rect b = PartBox(camera, part);
    if (b.empty()) continue;
    box = box.empty() ? b : (box | b);
  }
  return box;
}

void DrawBird(const Camera& camera, const ViewBackground& view, const BirdLighting& lighting,
              const std::vector<std::vector<Ellipsoid>>& samples, double min_coverage,
              std::uint8_t instance_id, BirdScratch& scratch, cv::Mat* image, cv::Mat* instances) {
  const int width = view.width;
  float* zbuffer = scratch.zbuffer.data();
  float colour[3];
  if (samples.size() == 1) {
    // Sharp: write straight into the frame through the z-buffer.
    for (const auto& part : samples.front()) {
      const PreparedPart p = Prepare(camera, part, PartBox(camera, part));
      for (int y = p.box.y; y < p.box.y + p.box.height; ++y) {
        auto* row = image ? image->ptr<cv::Vec3b>(y) : nullptr;
        auto* ids = instances ? instances->ptr<std::uint8_t>(y) : nullptr;
        for (int x = p.box.x; x < p.box.x + p.box.width; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * width + x;
          const float t = CastPart(p, lighting, view.ray_x[i], view.ray_y[i], colour);
          if (!(t < view.depth[i] && t < zbuffer[i])) continue;
          zbuffer[i] = t;
          if (row) {
            row[x] = cv::Vec3b(cv::saturate_cast<std::uint8_t>(colour[0]),
                               cv::saturate_cast<std::uint8_t>(colour[1]),
                               cv::saturate_cast<std::uint8_t>(colour[2]));
          }
          if (ids) ids[x] = instance_id;
        }
      }
    }
    return;
  }
  // Blurred: accumulate each sub-frame instant's nearest part over the swept box, then
  // composite the bird over the frame with its coverage as alpha.
  std::vector<std::vector<PreparedPart>> prepared(samples.size());
  cv::Rect region;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    for (const auto& part : samples[s]) {
      const cv::Rect box = PartBox(camera, part);
      if (box.empty()) continue;
      prepared[s].push_back(Prepare(camera, part, box));
      region = region.empty() ? box : (region | box);
    }
  }
  if (region.empty()) return;
  const std::size_t area = static_cast<std::size_t>(region.area());
  scratch.coverage.assign(area, 0.0f);
  scratch.colour_sum.assign(3 * area, 0.0f);
  scratch.depth_min.assign(area, kInfF);
  scratch.sample_depth.resize(area);
  scratch.sample_colour.resize(3 * area);
  for (const auto& parts : prepared) {
    std::fill(scratch.sample_depth.begin(), scratch.sample_depth.end(), kInfF);
    for (const auto& p : parts) {
      for (int y = p.box.y; y < p.box.y + p.box.height; ++y) {
        for (int x = p.box.x; x < p.box.x + p.box.width; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * width + x;
          const std::size_t r =
              static_cast<std::size_t>(y - region.y) * region.width + (x - region.x);
          const float t = CastPart(p, lighting, view.ray_x[i], view.ray_y[i], colour);
          if (!(t < view.depth[i] && t < scratch.sample_depth[r])) continue;
          scratch.sample_depth[r] = t;
          for (int k = 0; k < 3; ++k) scratch.sample_colour[3 * r + k] = colour[k];
        }
      }
    }
    for (std::size_t r = 0; r < area; ++r) {
      const float t = scratch.sample_depth[r];
      if (t == kInfF) continue;
      scratch.coverage[r] += 1;
      for (int k = 0; k < 3; ++k) scratch.colour_sum[3 * r + k] += scratch.sample_colour[3 * r + k];
      scratch.depth_min[r] = std::min(scratch.depth_min[r], t);
    }
  }
  const float n = static_cast<float>(samples.size());
  for (int y = region.y; y < region.y + region.height; ++y) {
    auto* row = image ? image->ptr<cv::Vec3b>(y) : nullptr;
    auto* ids = instances ? instances->ptr<std::uint8_t>(y) : nullptr;
    for (int x = region.x; x < region.x + region.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * width + x;
      const std::size_t r = static_cast<std::size_t>(y - region.y) * region.width + (x - region.x);
      const float alpha = scratch.coverage[r] / n;
      if (alpha == 0 || !(scratch.depth_min[r] < zbuffer[i])) continue;
      if (row) {
        for (int k = 0; k < 3; ++k) {
          row[x][k] = cv::saturate_cast<std::uint8_t>(row[x][k] * (1 - alpha) +
                                                      scratch.colour_sum[3 * r + k] / n);
        }
      }
      // Only a mostly opaque streak hides what lies behind it from later birds.
      if (alpha >= 0.5f) zbuffer[i] = scratch.depth_min[r];
      if (ids && alpha >= min_coverage) ids[x] = instance_id;
    }
  }
}

}  // namespace aviary
