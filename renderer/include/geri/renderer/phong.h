// The classic Phong illumination terms, shared by the renderer's Phong shading model
// (src/phong_shading.cpp) and its tests:
// I = I_E + K_A·I_AL + Σ_lights vis·(K_D·max(N·L, 0) + K_S·max(V·R, 0)^n)·I_L,
// with no light term where N·L <= 0 (Phong 1975, "Illumination for computer generated pictures").
// The lights' samples I_L come from lights.h.
#pragma once

#include "geri/core/vec.h"
#include "geri/scene/scene.h"

#include <cmath>

namespace geri {

// K_D·max(N·L, 0) + K_S·max(V·R, 0)^n for unit N, L (to the light) and V (to the viewer),
// times the light intensity; zero where N·L <= 0.
inline Vec3f phongDirect(const Material& m, const Vec3f& n, const Vec3f& toLight, const Vec3f& toViewer,
                         const Vec3f& lightIntensity) {
  const float nDotL = dot(n, toLight);
  if (!(nDotL > 0)) return Vec3f(0.0f);
  Vec3f reflectance = m.kd * nDotL;
  if (m.ks.x > 0 || m.ks.y > 0 || m.ks.z > 0) {
    const float vDotR = dot(toViewer, reflect(toLight, n));
    if (vDotR > 0) reflectance += m.ks * std::pow(vDotR, m.shininess);
  }
  return reflectance * lightIntensity;
}

// The terms that need no light: I_E + K_A·I_AL.
inline Vec3f phongEmissionAmbient(const Material& m, const Vec3f& ambient) { return m.emission + m.ka * ambient; }

}  // namespace geri
