// Emissive objects as area lights ("object" lights): the triangles of a mesh, or an exact sphere,
// sampled like the quad and sphere lights so that the Phong terms' mean over stratified samples
// is their integral over the emitting surface. Private to the renderer.
#pragma once

#include "geri/renderer/lights.h"
#include "geri/scene/frame.h"
#include "geri/scene/scene.h"

#include <vector>

namespace geri::detail {

class ObjectLight {
 public:
  // The object `light.object` as it is in `state` (its transform and its materials' emission at
  // the frame's time). Triangles whose material emits nothing are left out.
  ObjectLight(const Scene& scene, const FrameState& state, const Light& light);

  // One sample seen from p for (u, v) ∈ [0, 1)². Mesh: a triangle chosen in proportion to its
  // area times its mean emission (u, rescaled, then picks the point), a point uniform on it, and
  // I_L = L_e·|cos θ_light|/(r²·pdf) with pdf the density per unit area (emission is two-sided, as
  // the camera sees it). Sphere: as a sphere light of the object's radius times its mean scale.
  LightSample sample(const Vec3f& p, float u, float v) const;

 private:
  struct Triangle {
    Vec3f corner, edge1, edge2, emission;
  };
  std::vector<Triangle> triangles_;
  std::vector<float> cumulative_;  // running sums of area × mean emission
  Light sphere_;                   // for a sphere object: the equivalent sphere light
  bool isSphere_ = false;
};

}  // namespace geri::detail
