// Private to the scene module: what the geometry stage reads from the scene beyond the ops'
// options. Only a displacement's edge_pixels does: it measures edges in pixels at the camera,
// from the fields below and nothing else. They are declared once here (forEachField): the
// measure reads them, the geometry cache key holds every one of them, and a test changes each
// in turn. The stage reads no material field (materials are assigned to the mesh after it).
#pragma once

#include "geri/core/transform.h"
#include "geri/core/vec.h"
#include "geri/scene/scene.h"

#include <functional>
#include <vector>

namespace geri::detail {

struct PixelMeasure {
  Vec3f cameraPosition;      // camera.position
  Vec3f cameraLookAt;        // camera.look_at
  float fovY = 0;            // camera.fov_y, degrees
  int imageHeight = 0;       // render.height (the rendered one: --resolution applied)
  Transform worldFromObject; // the object's placement

  static PixelMeasure of(const Scene& scene, const Transform& worldFromObject);

  // visit(name, member) for each field, in the cache key's order.
  template <class Self, class Visit>
  static void forEachField(Self& self, Visit&& visit) {
    visit("camera.position", self.cameraPosition);
    visit("camera.look_at", self.cameraLookAt);
    visit("camera.fov_y", self.fovY);
    visit("render.height", self.imageHeight);
    visit("transform", self.worldFromObject);
  }

  // The length in pixels at the camera of the segment between two object-space points (0 behind
  // the camera): its world length over the pixel's width at the midpoint's depth. For
  // DisplaceOptions::pixelsBetween.
  std::function<float(const Vec3f&, const Vec3f&)> pixelsBetween() const;

  // Every field as numbers, for the geometry cache key's context.
  std::vector<double> cacheContext() const;
};

}  // namespace geri::detail
