#include "whitted_integrator.h"

#include "geri/renderer/ray_offset.h"

#include <cmath>
#include <limits>

namespace geri::detail {

namespace {

// Schlick's (1994) approximation of the Fresnel reflectance of a dielectric interface with
// relative index `ior`, from the cosine of the angle on the optically thinner side.
inline float schlickFresnel(float ior, float cosThinSide) {
  const float r0 = ((ior - 1.0f) / (ior + 1.0f)) * ((ior - 1.0f) / (ior + 1.0f));
  const float m = 1.0f - std::fmin(1.0f, std::fmax(0.0f, cosThinSide));
  return r0 + (1.0f - r0) * m * m * m * m * m;
}

}  // namespace

WhittedIntegrator::WhittedIntegrator(const Scene& scene, const FrameState& state, const EmbreeScene& embree,
                                     const SceneLights& lights, const LightVisibility& visibility,
                                     const SurfaceMaterials& materials)
    : scene_(scene), embree_(embree), lights_(lights), visibility_(visibility), materials_(materials) {
  for (const Material& m : state.materials) models_.push_back(&shadingModelFor(m));
}

// Radiance towards the ray that arrived along `direction` at `hit`: the shading model's local
// illumination, and at depth < max_depth the reflected, refracted and passed-through rays (Whitted 1980).
// `sampleKey` identifies the camera sample and the ray's place in its tree, for the light samples.
Vec3f WhittedIntegrator::shadeSurface(const SurfaceHit& hit, const Material& material, const Vec3f& direction,
                                      int depth, uint32_t sampleKey, TraceContext& context, size_t& shadowRays) const {
  const ShadingPoint point{hit.position, hit.geometricNormal, hit.shadingNormal, -direction};
  const LightSamples samples(lights_, visibility_, point, scene_.ambient, sampleKey, context, shadowRays);
  Vec3f radiance = models_[size_t(hit.material)]->shade(point, material, samples);
  if (depth >= scene_.render.maxDepth || !material.secondaryRays()) return radiance;
  const Vec3f& n = hit.shadingNormal;  // facing the incoming ray
  const float cosIncident = std::fmin(1.0f, std::fmax(0.0f, -dot(direction, n)));
  Vec3f reflected = material.reflectivity, transmitted(0.0f);
  Vec3f refractedDirection;
  if (material.transparency.x > 0 || material.transparency.y > 0 || material.transparency.z > 0) {
    // Snell: η = n_from / n_to; entering the object on its front face.
    const float eta = hit.frontFace ? 1.0f / material.ior : material.ior;
    const float sin2Transmitted = eta * eta * (1.0f - cosIncident * cosIncident);
    float fresnel = 1.0f;  // total internal reflection
    if (sin2Transmitted < 1.0f) {
      const float cosTransmitted = std::sqrt(1.0f - sin2Transmitted);
      refractedDirection = normalize(eta * direction + (eta * cosIncident - cosTransmitted) * n);
      fresnel = schlickFresnel(material.ior, eta <= 1.0f ? cosIncident : cosTransmitted);
    }
    reflected += material.transparency * fresnel;
    transmitted = material.transparency * (1.0f - fresnel);
  }
  const float opacity = material.opacity;
  radiance = radiance * opacity;
  Material scratch;
  auto trace = [&](const Vec3f& origin, const Vec3f& d, uint32_t branch) -> Vec3f {
    RTCRayHit rh = makeRay(origin, d, std::numeric_limits<float>::infinity(), context.time);
    rtcIntersect1(embree_.handle(), &context.rtc, &rh);
    if (Vec3f emitted; seesAreaLight(origin, d, rh, emitted)) return emitted;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return scene_.background;
    SurfaceHit next;
    surfaceAt(embree_, rh, origin, d, context.time, next);
    const uint32_t key = uint32_t(mixBits((uint64_t(sampleKey) << 2) | branch));
    return shadeSurface(next, materials_.at(next, scratch), d, depth + 1, key, context, shadowRays);
  };
  if (reflected.x > 0 || reflected.y > 0 || reflected.z > 0) {
    const Vec3f r = normalize(direction + 2.0f * cosIncident * n);
    radiance += opacity * reflected * trace(offsetRayOrigin(hit.position, hit.geometricNormal), r, 1);
  }
  if (transmitted.x > 0 || transmitted.y > 0 || transmitted.z > 0)
    radiance += opacity * transmitted * trace(offsetRayOrigin(hit.position, -hit.geometricNormal), refractedDirection, 2);
  if (opacity < 1.0f)
    radiance += (1.0f - opacity) * trace(offsetRayOrigin(hit.position, -hit.geometricNormal), direction, 3);
  return radiance;
}

}  // namespace geri::detail
