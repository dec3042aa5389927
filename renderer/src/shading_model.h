// Private to the renderer: the interface between the integrator and a shading model. The
// integrator hands a model the shading point, the material's terms there and an iterator over
// the light samples with their visibility; the model returns the radiance the surface sends
// towards the viewer by local illumination (the integrator adds reflected and refracted light).
// Phong (phong_shading.*) is one model; a new one (a toon or Gooch model, say) is its own
// .h/.cpp implementing ShadingModel and one line in shadingModelFor() (shading_model.cpp),
// without touching the integrator.
#pragma once

#include "light_visibility.h"
#include "scene_lights.h"
#include "surface_hit.h"
#include "geri/core/vec.h"
#include "geri/renderer/lights.h"
#include "geri/renderer/ray_offset.h"
#include "geri/scene/scene.h"

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace geri::detail {

// Where a surface is shaded, in world space.
struct ShadingPoint {
  Vec3f position;
  Vec3f geometricNormal;  // unit, facing the viewer
  Vec3f shadingNormal;    // unit, same hemisphere as geometricNormal (bent by normal and bump maps)
  Vec3f toViewer;         // unit
};

// Two terms of a shading model per light sample that share the sample's visibility (Gooch's tone
// and highlight): summed side by side, each exactly as a Vec3f alone, under one shadow ray.
struct LightTerms {
  Vec3f first, second;
  explicit LightTerms(float v) : first(v), second(v) {}
  LightTerms(const Vec3f& a, const Vec3f& b) : first(a), second(b) {}
  LightTerms& operator+=(const LightTerms& o) {
    first += o.first;
    second += o.second;
    return *this;
  }
  LightTerms operator*(float s) const { return {first * s, second * s}; }
  LightTerms operator*(const Vec3f& transmittance) const { return {first * transmittance, second * transmittance}; }
};

// Whether a light sample's unshadowed terms are worth a shadow ray: positive in some channel.
inline bool anyPositive(const Vec3f& v) { return v.x > 0 || v.y > 0 || v.z > 0; }
inline bool anyPositive(const LightTerms& t) { return anyPositive(t.first) || anyPositive(t.second); }

// The light samples at one shading point, each with its visibility: what a shading model
// iterates over. Costs no virtual call: models instantiate accumulate() with their own term.
class LightSamples {
 public:
  LightSamples(const SceneLights& lights, const LightVisibility& visibility, const ShadingPoint& point,
               const Vec3f& ambient, uint32_t sampleKey, TraceContext& context, size_t& shadowRays)
      : lights_(lights),
        visibility_(visibility),
        position_(point.position),
        shadowOrigin_(offsetRayOrigin(point.position, point.geometricNormal)),
        ambient_(ambient),
        sampleKey_(sampleKey),
        context_(context),
        shadowRays_(shadowRays) {}

  // The scene's ambient light I_AL.
  const Vec3f& ambient() const { return ambient_; }

  // Adds to `radiance`, light by light, unshadowed(sample) times the sample's visibility (the mean
  // over an area light's samples). The shadow ray is traced only where unshadowed(sample) is
  // positive in some channel; `unshadowed` maps a LightSample to a Radiance: a Vec3f, or a
  // LightTerms whose terms all take the one shadow ray's visibility.
  template <class Radiance, class Unshadowed>
  void accumulate(Radiance& radiance, Unshadowed&& unshadowed) const {
    lights_.accumulate(position_, sampleKey_, radiance, [&](const LightSample& ls, bool onSurface) {
      const Radiance direct = unshadowed(ls);
      if (!anyPositive(direct)) return Radiance(0.0f);
      if (onSurface) {
        // The sampled point lies on a surface of the scene: aim from the offset origin at it and
        // stop short by more than the offsets and the intersection's rounding.
        const Vec3f toPoint = position_ + ls.toLight * ls.distance - shadowOrigin_;
        const float distance = length(toPoint);
        if (!(distance > 0)) return Radiance(0.0f);
        return direct * visibility_.transmittance(shadowOrigin_, toPoint / distance, distance * (1.0f - 1e-4f),
                                                  context_, shadowRays_);
      }
      // Stop just short of the light so a light placed on a surface is not shadowed by it.
      const float distance = std::isinf(ls.distance) ? ls.distance : ls.distance * (1.0f - 1e-5f);
      return direct * visibility_.transmittance(shadowOrigin_, ls.toLight, distance, context_, shadowRays_);
    });
  }

  // Adds unlit(sample) light by light, weighted as accumulate() weighs it, with no shadow ray: for
  // the share of a model's light that shadows do not take (Gooch's tones on the side facing away).
  template <class Unlit>
  void accumulateUnshadowed(Vec3f& radiance, Unlit&& unlit) const {
    lights_.accumulate(position_, sampleKey_, radiance, [&](const LightSample& ls, bool) { return unlit(ls); });
  }

 private:
  const SceneLights& lights_;
  const LightVisibility& visibility_;
  Vec3f position_, shadowOrigin_, ambient_;
  uint32_t sampleKey_;
  TraceContext& context_;
  size_t& shadowRays_;
};

class ShadingModel {
 public:
  virtual ~ShadingModel() = default;
  // The radiance leaving `point` towards the viewer from emission and direct light, for the
  // material terms `terms` (textures and false colour already applied).
  virtual Vec3f shade(const ShadingPoint& point, const Material& terms, const LightSamples& lights) const = 0;
};

// The model that shades `material`, by its `shading` field.
const ShadingModel& shadingModelFor(const Material& material);

}  // namespace geri::detail
