// Every light type's sampling and emission, shared by the renderer and its tests: what a light
// delivers at a point (sampleLight for point, directional and spot lights, sampleAreaLight for
// quad and sphere lights; object lights in src/object_light.h) and where a ray sees an area
// light's emitting surface. A new light type is sampled here (and, for the renderer, dispatched
// in src/scene_lights.*), and read by the scene parser.
#pragma once

#include "geri/core/vec.h"
#include "geri/scene/scene.h"

#include <cmath>
#include <limits>

namespace geri {

// What one light delivers at a point, before visibility.
struct LightSample {
  Vec3f toLight;      // unit direction from the point to the light
  float distance;     // to the light; infinity for directional lights
  Vec3f intensity;    // I_L at the point: inverse-square falloff and spot cone applied
};

// A point or directional light's sample; for area lights see sampleAreaLight.
inline LightSample sampleLight(const Light& light, const Vec3f& p) {
  LightSample s;
  if (light.type == LightType::Directional) {
    s.toLight = -light.direction;
    s.distance = INFINITY;
    s.intensity = light.intensity;
    return s;
  }
  const Vec3f d = light.position - p;
  const float distance2 = dot(d, d);
  s.distance = std::sqrt(distance2);
  s.toLight = d / s.distance;
  s.intensity = light.intensity / distance2;
  if (light.type == LightType::Spot) {
    // Full inside the inner cone, zero outside the outer, smoothstep in cos between.
    const float cosAngle = dot(-s.toLight, light.direction);
    const float cosOuter = std::cos(light.outerAngle * float(M_PI / 180.0));
    const float cosInner = std::cos(light.innerAngle * float(M_PI / 180.0));
    float falloff;
    if (cosAngle >= cosInner) falloff = 1.0f;
    else if (cosAngle <= cosOuter) falloff = 0.0f;
    else {
      const float t = (cosAngle - cosOuter) / (cosInner - cosOuter);
      falloff = t * t * (3.0f - 2.0f * t);
    }
    s.intensity *= falloff;
  }
  return s;
}

// One sample of an area light of radiance L_e seen from p, for (u, v) ∈ [0, 1)²: the direction
// and distance to a point on it, and I_L such that the mean over stratified (u, v) of the Phong
// terms with it is their integral over the light. Quad: a point uniform in area, I_L =
// L_e·A·cos θ_light/r² (zero behind the quad). Sphere: a direction uniform in the cone the sphere
// subtends, I_L = L_e·Ω with Ω = 2π(1 − cos θ_max) (zero inside the sphere).
inline LightSample sampleAreaLight(const Light& light, const Vec3f& p, float u, float v) {
  LightSample s;
  s.intensity = Vec3f(0.0f);
  s.distance = 0;
  s.toLight = Vec3f(0, 1, 0);
  if (light.type == LightType::Quad) {
    const Vec3f q = light.corner + u * light.edge1 + v * light.edge2;
    const Vec3f d = q - p;
    const float distance2 = dot(d, d);
    if (!(distance2 > 0)) return s;
    s.distance = std::sqrt(distance2);
    s.toLight = d / s.distance;
    const Vec3f areaNormal = cross(light.edge1, light.edge2);  // length = area
    const float cosLight = -dot(areaNormal, s.toLight);        // times the area
    if (cosLight > 0) s.intensity = light.intensity * (cosLight / distance2);
    return s;
  }
  const Vec3f toCentre = light.position - p;
  const float d2 = dot(toCentre, toCentre), r2 = light.radius * light.radius;
  if (!(d2 > r2)) return s;
  const float d = std::sqrt(d2);
  const Vec3f w = toCentre / d;
  const float cosMax = std::sqrt(std::fmax(0.0f, 1.0f - r2 / d2));
  const float cosTheta = 1.0f - u * (1.0f - cosMax), sinTheta = std::sqrt(std::fmax(0.0f, 1.0f - cosTheta * cosTheta));
  const float phi = 2.0f * float(M_PI) * v;
  // A frame around w (Frisvad-style branch on the largest axis).
  const Vec3f a = std::fabs(w.x) > 0.9f ? Vec3f(0, 1, 0) : Vec3f(1, 0, 0);
  const Vec3f t1 = normalize(cross(w, a)), t2 = cross(w, t1);
  s.toLight = normalize(cosTheta * w + sinTheta * (std::cos(phi) * t1 + std::sin(phi) * t2));
  // The nearer intersection with the sphere along toLight.
  const float b = dot(s.toLight, toCentre), disc = b * b - (d2 - r2);
  s.distance = b - std::sqrt(std::fmax(0.0f, disc));
  s.intensity = light.intensity * (2.0f * float(M_PI) * (1.0f - cosMax));
  return s;
}

// Where a ray from `origin` along the unit `direction` meets an area light's emitting surface
// nearer than `tMax`: the distance, or infinity where it does not. A quad is seen from the side
// it emits to (from behind it is not there: lights are not geometry and block nothing); a sphere
// light from outside.
inline float areaLightDistance(const Light& light, const Vec3f& origin, const Vec3f& direction, float tMax) {
  constexpr float kMiss = std::numeric_limits<float>::infinity();
  if (light.type == LightType::Quad) {
    const Vec3f n = cross(light.edge1, light.edge2);
    const float facing = dot(direction, n);
    if (!(facing < 0)) return kMiss;
    const float t = dot(light.corner - origin, n) / facing;
    if (!(t > 0 && t < tMax)) return kMiss;
    // q = s·edge1 + t·edge2: s = ((q × edge2)·n)/|n|², t = ((edge1 × q)·n)/|n|².
    const Vec3f q = origin + t * direction - light.corner;
    const float n2 = dot(n, n);
    const float a = dot(cross(q, light.edge2), n) / n2, b = dot(cross(light.edge1, q), n) / n2;
    return a >= 0 && a <= 1 && b >= 0 && b <= 1 ? t : kMiss;
  }
  if (light.type != LightType::Sphere) return kMiss;
  const Vec3f toCentre = light.position - origin;
  const float b = dot(direction, toCentre), c = dot(toCentre, toCentre) - light.radius * light.radius;
  if (!(c > 0)) return kMiss;  // inside
  const float disc = b * b - c;
  if (!(disc >= 0) || b <= 0) return kMiss;
  // The nearer root in the cancellation-free form c / (b + √disc).
  const float t = c / (b + std::sqrt(disc));
  return t > 0 && t < tMax ? t : kMiss;
}

}  // namespace geri
