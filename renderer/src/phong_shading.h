// Private to the renderer: Phong's model (phong.h's terms) as a ShadingModel.
#pragma once

#include "shading_model.h"

namespace geri::detail {

// I_E + K_A·I_AL + Σ_light samples vis·(K_D·max(N·L, 0) + K_S·max(V·R, 0)^n)·I_L.
class PhongShading final : public ShadingModel {
 public:
  Vec3f shade(const ShadingPoint& point, const Material& terms, const LightSamples& lights) const override;
};

}  // namespace geri::detail
