// Private to the renderer: the integrator's shadow rays. How much of a light sample reaches a
// shading point past the scene's surfaces (Whitted's shadow rays: opaque surfaces block,
// transmitting ones attenuate without refracting).
#pragma once

#include "embree_scene.h"
#include "surface_hit.h"
#include "geri/scene/scene.h"

#include <cstddef>
#include <vector>

namespace geri::detail {

class LightVisibility {
 public:
  // `materials`: the frame's materials, indexed as SurfaceHit::material.
  LightVisibility(const EmbreeScene& embree, const std::vector<Material>& materials);

  // The fraction of light that reaches `origin` from `distance` along the unit `direction`: 0 or 1
  // past opaque surfaces; through transmitting ones, the product over the surfaces crossed of
  // (1 − opacity) + opacity·transparency. Counts the rays it traces in `shadowRays`.
  Vec3f transmittance(const Vec3f& origin, const Vec3f& direction, float distance, TraceContext& context,
                      size_t& shadowRays) const {
    if (anyTransmits_) return transmittanceThrough(origin, direction, distance, context, shadowRays);
    RTCRay shadow = makeRay(origin, direction, distance, context.time).ray;
    rtcOccluded1(embree_.handle(), &context.rtc, &shadow);
    ++shadowRays;
    return Vec3f(shadow.tfar >= 0.0f ? 1.0f : 0.0f);  // Embree sets tfar to -inf when occluded
  }

 private:
  // transmittance() where some material lets shadow rays through: one ray per surface crossed.
  // Out of line, so the opaque scenes' one occlusion ray inlines into the shading model's loop.
  Vec3f transmittanceThrough(Vec3f origin, const Vec3f& direction, float distance, TraceContext& context,
                             size_t& shadowRays) const;

  const EmbreeScene& embree_;
  const std::vector<Material>& materials_;
  bool anyTransmits_ = false;  // some material lets shadow rays through
};

}  // namespace geri::detail
