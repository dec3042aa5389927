#include "sections/camera_section.h"

#include "sections/animation_section.h"

namespace geri::detail {

void readCameraSection(const Node& node, Camera& c, CameraMotion& motion) {
  ObjectReader o(node, {"position", "look_at", "up", "fov_y", "aperture_radius", "focus_distance", "animation"});
  o.finish();
  if (auto v = o.optional("aperture_radius")) c.apertureRadius = float(v->number(0, 1e6));
  if (auto v = o.optional("focus_distance")) {
    c.focusDistance = float(v->number());
    if (!(c.focusDistance > 0)) v->fail("expected a distance > 0 (or leave it out to focus at \"look_at\")");
  }
  if (auto v = o.optional("position")) c.position = v->vec3();
  if (auto v = o.optional("look_at")) c.lookAt = v->vec3();
  if (auto v = o.optional("up")) c.up = v->vec3();
  if (auto v = o.optional("fov_y")) {
    c.fovY = float(v->number());
    if (!(c.fovY > 0 && c.fovY < 180)) v->fail("field of view must lie strictly between 0 and 180 degrees");
  }
  const Vec3f forward = c.lookAt - c.position;
  if (!(length(forward) > 0)) node.fail("\"position\" and \"look_at\" are the same point; expected distinct points");
  if (!(length(cross(forward, c.up)) > 1e-6f * length(forward) * length(c.up)))
    node.fail("\"up\" is zero or parallel to the viewing direction; expected a vector across it");
  if (auto a = o.optional("animation")) motion = readCameraAnimation(*a, c);
}

}  // namespace geri::detail
