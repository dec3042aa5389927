#include "gooch_shading.h"

#include <algorithm>
#include <cmath>

namespace geri::detail {

Vec3f goochCool(const Material& terms) { return terms.goochCool + terms.goochAlpha * terms.kd; }
Vec3f goochWarm(const Material& terms) { return terms.goochWarm + terms.goochBeta * terms.kd; }

Vec3f goochTone(const Material& terms, float nDotL) {
  const float t = (1.0f + std::clamp(nDotL, -1.0f, 1.0f)) * 0.5f;
  return t * goochWarm(terms) + (1.0f - t) * goochCool(terms);
}

Vec3f GoochShading::shade(const ShadingPoint& point, const Material& terms, const LightSamples& lights) const {
  const Vec3f cool = goochCool(terms), warmMinusCool = goochWarm(terms) - cool;
  Vec3f radiance = terms.emission;
  // The tone up to N·L = 0, unshadowed.
  lights.accumulateUnshadowed(radiance, [&](const LightSample& ls) {
    const float t = (1.0f + std::clamp(dot(point.shadingNormal, ls.toLight), -1.0f, 0.0f)) * 0.5f;
    return (cool + t * warmMinusCool) * ls.intensity;
  });
  // The rest, and the highlight, where the light reaches. warmMinusCool may be negative in a
  // channel, so the shadowed light is summed as I_L·max(N·L, 0)/2 (never negative) and weighted
  // after: the weight is the same for every light.
  auto litPart = [&](const LightSample& ls) {
    const float nDotL = dot(point.shadingNormal, ls.toLight);
    if (!(nDotL > 0)) return Vec3f(0.0f);
    return ls.intensity * (nDotL * 0.5f);
  };
  if (!(terms.ks.x > 0 || terms.ks.y > 0 || terms.ks.z > 0)) {
    Vec3f lit(0.0f);
    lights.accumulate(lit, litPart);
    return radiance + lit * warmMinusCool;
  }
  // With a highlight, both terms take each light sample's one shadow ray.
  LightTerms litAndHighlight(0.0f);
  lights.accumulate(litAndHighlight, [&](const LightSample& ls) {
    if (!(dot(point.shadingNormal, ls.toLight) > 0)) return LightTerms(0.0f);
    const float vDotR = dot(point.toViewer, reflect(ls.toLight, point.shadingNormal));
    return LightTerms(litPart(ls), vDotR > 0 ? terms.ks * std::pow(vDotR, terms.shininess) * ls.intensity : Vec3f(0.0f));
  });
  return radiance + litAndHighlight.first * warmMinusCool + litAndHighlight.second;
}

}  // namespace geri::detail
