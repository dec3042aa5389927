#include "scene_lights.h"

namespace geri::detail {

SceneLights::SceneLights(const Scene& scene, const FrameState& state)
    : lights_(&state.lights), grid_(uint32_t(scene.render.lightSamples)) {
  for (const Light& l : state.lights) {
    anyArea_ = anyArea_ || l.isArea();
    objectLights_.emplace_back();
    if (l.type == LightType::Object) objectLights_.back().emplace(scene, state, l);
  }
}

bool SceneLights::seenAlong(const Vec3f& origin, const Vec3f& direction, float nearest, Vec3f& emitted) const {
  const Light* seen = nullptr;
  for (const Light& light : *lights_) {
    const float t = areaLightDistance(light, origin, direction, nearest);
    if (t < nearest) nearest = t, seen = &light;
  }
  if (seen) emitted = seen->intensity;
  return seen != nullptr;
}

}  // namespace geri::detail
