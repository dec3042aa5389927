#include "light_visibility.h"

#include "geri/renderer/ray_offset.h"

#include <cmath>

namespace geri::detail {

namespace {

// Bounds the surfaces a shadow ray passes through before it counts as blocked.
constexpr int kMaxShadowCrossings = 64;

}  // namespace

LightVisibility::LightVisibility(const EmbreeScene& embree, const std::vector<Material>& materials)
    : embree_(embree), materials_(materials) {
  for (const Material& m : materials) anyTransmits_ = anyTransmits_ || m.transmits();
}

Vec3f LightVisibility::transmittance(Vec3f origin, const Vec3f& direction, float distance, TraceContext& context,
                                     size_t& shadowRays) const {
  if (!anyTransmits_) {
    RTCRay shadow = makeRay(origin, direction, distance, context.time).ray;
    rtcOccluded1(embree_.handle(), &context.rtc, &shadow);
    ++shadowRays;
    return Vec3f(shadow.tfar >= 0.0f ? 1.0f : 0.0f);  // Embree sets tfar to -inf when occluded
  }
  Vec3f passed(1.0f);
  for (int crossing = 0; crossing < kMaxShadowCrossings; ++crossing) {
    RTCRayHit rh = makeRay(origin, direction, distance, context.time);
    rtcIntersect1(embree_.handle(), &context.rtc, &rh);
    ++shadowRays;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return passed;
    const SurfaceHit hit = surfaceAt(embree_, rh, origin, direction, context.time);
    const Material& m = materials_[size_t(hit.material)];
    if (!m.transmits()) return Vec3f(0.0f);
    passed = passed * (Vec3f(1.0f - m.opacity) + m.opacity * m.transparency);
    if (!(passed.x > 0 || passed.y > 0 || passed.z > 0)) return Vec3f(0.0f);
    if (!std::isinf(distance)) distance -= length(hit.position - origin);
    if (!(distance > 0)) return passed;
    origin = offsetRayOrigin(hit.position, -hit.geometricNormal);
  }
  return Vec3f(0.0f);
}

}  // namespace geri::detail
