#include "shading_model.h"

#include "phong_shading.h"

namespace geri::detail {

const ShadingModel& shadingModelFor(const Material&) {
  static const PhongShading phong;
  return phong;
}

}  // namespace geri::detail
