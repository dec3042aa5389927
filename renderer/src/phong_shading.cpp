#include "phong_shading.h"

#include "geri/renderer/phong.h"

namespace geri::detail {

Vec3f PhongShading::shade(const ShadingPoint& point, const Material& terms, const LightSamples& lights) const {
  Vec3f radiance = phongEmissionAmbient(terms, lights.ambient());
  lights.accumulate(radiance, [&](const LightSample& ls) {
    return phongDirect(terms, point.shadingNormal, ls.toLight, point.toViewer, ls.intensity);
  });
  return radiance;
}

}  // namespace geri::detail
