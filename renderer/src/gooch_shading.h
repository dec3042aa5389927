// Private to the renderer: Gooch, Gooch, Shirley & Cohen's (1998) cool-to-warm tone model, "A
// non-photorealistic lighting model for automatic technical illustration", §4.2, as a ShadingModel.
#pragma once

#include "shading_model.h"

namespace geri::detail {

// k_cool = cool + α·K_D, k_warm = warm + β·K_D.
Vec3f goochCool(const Material& terms);
Vec3f goochWarm(const Material& terms);

// The unshadowed tone at N·L: t·k_warm + (1 − t)·k_cool with t = (1 + N·L)/2, so k_warm where the
// surface faces the light and k_cool where it faces away (the paper's §4.2 text and its
// two-opposed-lights construction; its printed equation swaps the two labels).
Vec3f goochTone(const Material& terms, float nDotL);

// I_E + Σ_lights I_L·(k_cool + min(t, ½)·(k_warm − k_cool) + vis·max(N·L, 0)/2·(k_warm − k_cool)):
// Gooch's tone per light, whose part from N·L > 0 shadows take, so a shadowed point has the tone
// of N·L = 0 (as a shadowed Phong point loses its N·L > 0 light) and the unlit side keeps its
// cool ramp. The highlight is Phong's K_S term, shadowed by the same ray as the tone (one per light
// sample).
class GoochShading final : public ShadingModel {
 public:
  Vec3f shade(const ShadingPoint& point, const Material& terms, const LightSamples& lights) const override;
};

}  // namespace geri::detail
