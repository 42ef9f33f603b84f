// Cast shadows on the aviary's floor and walls under parallel sunlight. Each caster is
// projected onto each receiving plane along the light (an ellipsoid's shadow on a plane is an
// exact ellipse; a perch's or pole's a quad per piece), the polygon is projected into the view
// and filled where the view sees that plane, and the filled mask is softened and darkens the
// image. Cheap (work ~ shadow area) and consistent across views, since it is geometry.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "aviary/geometry/camera.h"
#include "aviary/sim/render.h"
#include "aviary/sim/render_background.h"
#include "aviary/sim/render_birds.h"
#include "aviary/sim/scene.h"

namespace aviary {

// A receiving plane {x : normal . x = offset} seen as `surface`.
struct ShadowPlane {
  Eigen::Vector3d normal;
  double offset = 0;
  Surface surface = Surface::kNone;
};

// The floor and four walls of the aviary.
std::vector<ShadowPlane> ShadowPlanes(const AviaryScene& scene);

// Shadow of an ellipsoid on `plane` along `light` (direction of travel), as `points` points
// of its outline in the world; empty when the plane is not beyond the ellipsoid along the
// light.
std::vector<Eigen::Vector3d> EllipsoidShadow(const Ellipsoid& caster, const ShadowPlane& plane,
                                             const Eigen::Vector3d& light, int points = 20);

// Darkens `image` (the view's background, before the birds) where `casters` and, when the
// options say so, the scene's perches and poles cast shadows. `mask` is scratch space of the
// image's size that must be zero on entry; it is left zero.
void DrawShadows(const Camera& camera, const ViewBackground& view, const AviaryScene& scene,
                 const std::vector<Ellipsoid>& casters, const Eigen::Vector3d& light,
                 const RenderOptions& options, cv::Mat* mask, cv::Mat* image);

}  // namespace aviary
