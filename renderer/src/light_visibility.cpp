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

Vec3f LightVisibility::transmittanceThrough(Vec3f origin, const Vec3f& direction, float distance,
                                            TraceContext& context, size_t& shadowRays) const {
  Vec3f passed(1.0f);
  for (int crossing = 0; crossing < kMaxShadowCrossings; ++crossing) {
    RTCRayHit rh = makeRay(origin, direction, distance, context.time);
    rtcIntersect1(embree_.handle(), &context.rtc, &rh);
    ++shadowRays;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return passed;
    SurfaceHit hit;
    surfaceAt(embree_, rh, origin, direction, context.time, hit);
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
