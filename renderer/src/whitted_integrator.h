// Private to the renderer: the Whitted (1980) integrator. The radiance along a camera ray: the
// area light or background it sees, or at its first surface the shading model's local
// illumination plus, up to render.max_depth, the reflected, refracted and passed-through rays.
// It knows lights, materials, shading models and the film only through their interfaces.
#pragma once

#include "embree_scene.h"
#include "light_visibility.h"
#include "materials.h"
#include "scene_lights.h"
#include "shading_model.h"
#include "surface_hit.h"
#include "geri/scene/scene.h"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace geri::detail {

// What a camera ray sees first.
enum class RaySees { Background, AreaLight, Surface };

// The first surface a camera ray sees, for the film's AOVs: the hit as shaded and its terms.
// Reused across a tile's samples: every field read is set per hit.
struct VisibleSurface {
  SurfaceHit hit;                      // shading normal bent by normal and bump maps
  const Material* terms = nullptr;     // the shading terms at the hit (may point to `scratch`)
  Material scratch;                    // per-hit terms (false colour, textures)
};

class WhittedIntegrator {
 public:
  WhittedIntegrator(const Scene& scene, const FrameState& state, const EmbreeScene& embree, const SceneLights& lights,
                    const LightVisibility& visibility, const SurfaceMaterials& materials);

  // What the camera ray from `origin` along the unit `direction`, already traced into `rh` (at
  // context.time), brings back: sets `radiance` and, where it sees a surface, fills `visible`.
  // The caller traces the camera rays, in packets. `sampleKey` identifies the camera sample
  // (for the light samples); `shadowRays` counts the shadow rays traced.
  // Inline: it runs once per camera sample, and the film's accumulation follows it.
  RaySees cameraHit(const Vec3f& origin, const Vec3f& direction, const RTCRayHit& rh, uint32_t sampleKey,
                    TraceContext& context, size_t& shadowRays, Vec3f& radiance, VisibleSurface& visible) const {
    if (seesAreaLight(origin, direction, rh, radiance)) return RaySees::AreaLight;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
      radiance = scene_.background;
      return RaySees::Background;
    }
    surfaceAt(embree_, rh, origin, direction, context.time, visible.hit);
    visible.terms = &materials_.at(visible.hit, visible.scratch);
    radiance = shadeSurface(visible.hit, *visible.terms, direction, 0, sampleKey, context, shadowRays);
    return RaySees::Surface;
  }

 private:
  Vec3f shadeSurface(const SurfaceHit& hit, const Material& material, const Vec3f& direction, int depth,
                     uint32_t sampleKey, TraceContext& context, size_t& shadowRays) const;
  // Whether the ray (traced into `rh`) sees an area light before the surface it hit, and that
  // light's radiance L_e in `emitted`.
  bool seesAreaLight(const Vec3f& origin, const Vec3f& direction, const RTCRayHit& rh, Vec3f& emitted) const {
    if (!lights_.anyArea()) return false;
    const float nearest =
        rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? std::numeric_limits<float>::infinity() : rh.ray.tfar;
    return lights_.seenAlong(origin, direction, nearest, emitted);
  }

  const Scene& scene_;
  const EmbreeScene& embree_;
  const SceneLights& lights_;
  const LightVisibility& visibility_;
  const SurfaceMaterials& materials_;
  std::vector<const ShadingModel*> models_;  // per frame material
};

}  // namespace geri::detail
