#include "geometry_ops_pixel_measure.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace geri::detail {

PixelMeasure PixelMeasure::of(const Scene& scene, const Transform& worldFromObject) {
  PixelMeasure m;
  m.cameraPosition = scene.camera.position;
  m.cameraLookAt = scene.camera.lookAt;
  m.fovY = scene.camera.fovY;
  m.imageHeight = scene.render.height;
  m.worldFromObject = worldFromObject;
  return m;
}

std::function<float(const Vec3f&, const Vec3f&)> PixelMeasure::pixelsBetween() const {
  const Vec3f position = cameraPosition, forward = normalize(cameraLookAt - cameraPosition);
  const float pixelsPerUnitAtUnitDepth = float(imageHeight) / (2.0f * std::tan(fovY * float(M_PI) / 360.0f));
  // Closer than 1 % of the distance to look_at counts as that close: refining without bound
  // where a surface passes through the eye would only fill memory.
  const float nearest = 0.01f * length(cameraLookAt - cameraPosition);
  const Transform placement = worldFromObject;
  return [=](const Vec3f& a, const Vec3f& b) {
    const Vec3f wa = placement.applyToPoint(a), wb = placement.applyToPoint(b);
    const float depth = dot(0.5f * (wa + wb) - position, forward);
    if (!(depth > 0)) return 0.0f;
    return length(wa - wb) * pixelsPerUnitAtUnitDepth / std::max(depth, nearest);
  };
}

std::vector<double> PixelMeasure::cacheContext() const {
  std::vector<double> context;
  forEachField(*this, [&context](const char*, const auto& field) {
    using T = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<T, Vec3f>) {
      context.insert(context.end(), {field.x, field.y, field.z});
    } else if constexpr (std::is_arithmetic_v<T>) {
      context.push_back(double(field));
    } else {
      static_assert(std::is_same_v<T, Transform>, "a field the cache context cannot hold");
      context.insert(context.end(), field.rowMajor().begin(), field.rowMajor().end());
    }
  });
  return context;
}

}  // namespace geri::detail
