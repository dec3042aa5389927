// Private to the renderer: the lights of one frame as the integrator uses them. Each light's
// samples seen from a shading point (one for point, directional and spot lights; a stratified
// set for area and object lights) and the area lights a ray sees. The samples themselves come
// from geri/renderer/lights.h and object_light.h; a new light type is dispatched here.
#pragma once

#include "object_light.h"
#include "sampling.h"
#include "geri/renderer/lights.h"
#include "geri/scene/frame.h"
#include "geri/scene/scene.h"

#include <cstdint>
#include <optional>
#include <vector>

namespace geri::detail {

class SceneLights {
 public:
  // The lights of `state` (the frame's time), with `scene.render.lightSamples` samples per area light.
  SceneLights(const Scene& scene, const FrameState& state);

  // Whether some light is a quad or a sphere, which rays can see.
  bool anyArea() const { return anyArea_; }

  // Whether a ray from `origin` along the unit `direction` sees an area light nearer than
  // `nearest`, and that light's radiance L_e in `emitted`.
  bool seenAlong(const Vec3f& origin, const Vec3f& direction, float nearest, Vec3f& emitted) const;

  // Adds to `radiance`, light by light, contribution(sample, onSurface) for a point, directional
  // or spot light's one sample, and the mean of it over an area light's stratified samples at p
  // (one pattern per (sampleKey, light)). `onSurface`: the sampled point lies on a surface of the
  // scene (object lights), which a shadow ray must stop short of. `Radiance`: a Vec3f, or
  // several summed side by side (LightTerms), each as a Vec3f alone would be.
  template <class Radiance, class Contribution>
  void accumulate(const Vec3f& p, uint32_t sampleKey, Radiance& radiance, Contribution&& contribution) const {
    for (size_t l = 0; l < lights_->size(); ++l) {
      const Light& light = (*lights_)[l];
      if (!light.isArea()) {
        radiance += contribution(sampleLight(light, p), false);
        continue;
      }
      const uint32_t pattern = uint32_t(mixBits((uint64_t(sampleKey) << 16) ^ l));
      Radiance sum(0.0f);
      for (uint32_t k = 0; k < grid_.count; ++k) {
        const Vec2f u = cmjSample(k, grid_, pattern);
        sum += light.type == LightType::Object ? contribution(objectLights_[l]->sample(p, u.x, u.y), true)
                                               : contribution(sampleAreaLight(light, p, u.x, u.y), false);
      }
      radiance += sum * (1.0f / float(grid_.count));
    }
  }

 private:
  const std::vector<Light>* lights_;
  SampleGrid grid_;
  bool anyArea_ = false;
  std::vector<std::optional<ObjectLight>> objectLights_;  // per light: the emitter of an "object" light
};

}  // namespace geri::detail
