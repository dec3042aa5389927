// Private to the renderer: material and texture evaluation. A hit's shading terms — the scene
// material's, a false-colour material's colour map of a mesh attribute, or textured terms
// filtered over the pixel's footprint on the surface — and its shading normal bent by normal and
// bump maps.
#pragma once

#include "surface_hit.h"
#include "geri/core/texture_sampler.h"
#include "geri/core/vec.h"
#include "geri/renderer/camera.h"
#include "geri/scene/scene.h"

#include <vector>

namespace geri::detail {

class SurfaceMaterials {
 public:
  // `materials`: the frame's, indexed as SurfaceHit::material; `camera`: the frame's, whose
  // neighbouring pixels give texture footprints; `textures` may be null when the scene has none.
  SurfaceMaterials(const Scene& scene, const std::vector<Material>& materials, const PerspectiveCamera& camera,
                   const TextureSampler* textures);

  // The hit's shading terms: its material itself, or for a false-colour or textured one its
  // terms at the hit, written in `scratch`. A normal or bump texture bends hit.shadingNormal.
  const Material& at(SurfaceHit& hit, Material& scratch) const {
    const Material& material = materials_[size_t(hit.material)];
    const VertexAttribute* shown = visualized_[size_t(hit.objectIndex)][size_t(hit.material)];
    if (!shown && !material.textured() && !hit.hasColor) return material;  // inline: most hits take this path
    return termsAt(hit, material, shown, scratch);
  }

 private:
  // at() for a textured or false-colour material (`shown`: the attribute it shows, or null).
  const Material& termsAt(SurfaceHit& hit, const Material& material, const VertexAttribute* shown,
                          Material& scratch) const;
  void uvFootprint(const SurfaceHit& hit, Vec2f& dx, Vec2f& dy) const;
  const Material& texturedAt(SurfaceHit& hit, const Material& material, Material& scratch) const;
  void bendNormal(SurfaceHit& hit, const Material& material, const Vec2f& dx, const Vec2f& dy) const;
  // Texture `texture` at surface UV `uv` over the footprint (dx, dy), through its UV transform.
  Vec3f sample(int texture, const Vec2f& uv, const Vec2f& dx, const Vec2f& dy) const;

  // A texture's UV transform (Texture::uvTransform) as the affine map
  // (u', v') = (uu·u + uv·v + u0, vu·u + vv·v + v0); the identity is flagged, so that lookups
  // through it take the hit's UV as they are.
  struct UvMap {
    bool identity = true;
    float uu = 1, uv = 0, vu = 0, vv = 1, u0 = 0, v0 = 0;
  };

  const std::vector<Material>& materials_;
  const PerspectiveCamera& camera_;
  const TextureSampler* textures_;
  int spp_;
  std::vector<UvMap> uvMaps_;  // per scene texture
  // Per object and scene material: the mesh attribute a false-colour material shows, or null.
  std::vector<std::vector<const VertexAttribute*>> visualized_;
};

}  // namespace geri::detail
