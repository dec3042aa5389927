#include "materials.h"

#include <algorithm>
#include <cmath>

namespace geri::detail {

namespace {

// The terms shading reads, without the strings and textures: per-hit materials copy only these.
inline void copyShadingTerms(const Material& from, Material& to) {
  to.ka = from.ka;
  to.kd = from.kd;
  to.ks = from.ks;
  to.shininess = from.shininess;
  to.emission = from.emission;
  to.reflectivity = from.reflectivity;
  to.transparency = from.transparency;
  to.ior = from.ior;
  to.opacity = from.opacity;
}

// Vertex colours multiply kd and ka, after their textures (as glTF's base colour is factor ×
// texture × COLOR_0). False-colour materials show their attribute and ignore them.
inline void applyVertexColor(const SurfaceHit& hit, Material& terms) {
  if (!hit.hasColor) return;
  terms.kd = terms.kd * hit.color;
  terms.ka = terms.ka * hit.color;
}

}  // namespace

SurfaceMaterials::SurfaceMaterials(const Scene& scene, const std::vector<Material>& materials,
                                   const PerspectiveCamera& camera, const TextureSampler* textures)
    : materials_(materials), camera_(camera), textures_(textures), spp_(scene.render.spp) {
  for (const Texture& texture : scene.textures) {
    UvMap map;
    const UvTransform& t = texture.uvTransform;
    if (!t.identity()) {
      // uv' = offset + R(rotation)·(scale ⊙ uv).
      const double c = std::cos(double(t.rotation)), s = std::sin(double(t.rotation));
      map = {false, float(c * t.scale.x), float(-s * t.scale.y), float(s * t.scale.x), float(c * t.scale.y),
             t.offset.x, t.offset.y};
    }
    uvMaps_.push_back(map);
  }
  visualized_.resize(scene.objects.size());
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    visualized_[o].assign(scene.materials.size(), nullptr);
    for (size_t m = 0; m < scene.materials.size(); ++m) {
      const std::string& name = scene.materials[m].visualize.attribute;
      if (name.empty()) continue;
      for (const VertexAttribute& a : scene.objects[o].mesh.vertexAttributes)
        if (a.name == name) {
          visualized_[o][m] = &a;
          break;
        }
    }
  }
}

const Material& SurfaceMaterials::termsAt(SurfaceHit& hit, const Material& material, const VertexAttribute* shown,
                                          Material& scratch) const {
  if (!shown) {
    if (material.textured()) texturedAt(hit, material, scratch);  // writes the terms into scratch
    else copyShadingTerms(material, scratch);
    applyVertexColor(hit, scratch);
    return scratch;
  }
  const Visualization& vis = material.visualize;
  const float value = interpolate(*shown, hit.triangle, hit.u, hit.v, 0);
  copyShadingTerms(material, scratch);
  scratch.kd = colormapColour(vis.colormap, (value - vis.low) / (vis.high - vis.low));
  scratch.ka = scratch.kd;
  return scratch;
}

// The pixel's footprint in texture coordinates: dx and dy, the (u, v) steps of one pixel in x and
// in y at the hit.
void SurfaceMaterials::uvFootprint(const SurfaceHit& hit, Vec2f& dx, Vec2f& dy) const {
  // The footprint (after pbrt-v4's camera-based approximation): where the rays through the
  // neighbouring pixels meet the hit's tangent plane, shrunk by the pixel's samples, which
  // already average over the pixel.
  Vec3f dpdx(0.0f), dpdy(0.0f);
  float fx, fy;
  if (camera_.project(hit.position, fx, fy)) {
    const Vec3f& n = hit.geometricNormal;
    auto onPlane = [&](float x, float y) {
      Vec3f o, d;
      camera_.generateRay(x, y, o, d);
      const float dn = dot(d, n);
      return std::fabs(dn) > 1e-8f ? o + d * (dot(hit.position - o, n) / dn) : hit.position;
    };
    const float scale = std::fmax(0.125f, 1.0f / std::sqrt(float(spp_)));
    dpdx = (onPlane(fx + 1, fy) - hit.position) * scale;
    dpdy = (onPlane(fx, fy + 1) - hit.position) * scale;
  }
  // dp = du·dp/du + dv·dp/dv in the least-squares sense.
  const float uu = dot(hit.dpdu, hit.dpdu), uv = dot(hit.dpdu, hit.dpdv), vv = dot(hit.dpdv, hit.dpdv);
  const float det = uu * vv - uv * uv;
  dx = Vec2f(0, 0);
  dy = Vec2f(0, 0);
  if (det > 1e-30f) {
    auto solve = [&](const Vec3f& dp) {
      const float bu = dot(dp, hit.dpdu), bv = dot(dp, hit.dpdv);
      return Vec2f((vv * bu - uv * bv) / det, (uu * bv - uv * bu) / det);
    };
    dx = solve(dpdx);
    dy = solve(dpdy);
  }
}

// A textured material's terms at the hit: kd and ka, ks, emission scaled by their textures at
// the hit's UV (untextured where the surface has no UVs), filtered over the pixel's footprint.
const Material& SurfaceMaterials::texturedAt(SurfaceHit& hit, const Material& material, Material& scratch) const {
  copyShadingTerms(material, scratch);
  if (!hit.hasUv) return scratch;
  Vec2f dx, dy;
  uvFootprint(hit, dx, dy);
  auto lookup = [&](int texture) { return sample(texture, hit.uv, dx, dy); };
  if (material.kdTexture >= 0) {
    const Vec3f t = lookup(material.kdTexture);
    scratch.kd = material.kd * t;
    scratch.ka = material.ka * t;
  }
  if (material.ksTexture >= 0) scratch.ks = material.ks * lookup(material.ksTexture);
  if (material.emissionTexture >= 0) scratch.emission = material.emission * lookup(material.emissionTexture);
  if (material.normalTexture >= 0 || material.bumpTexture >= 0) bendNormal(hit, material, dx, dy);
  return scratch;
}

Vec3f SurfaceMaterials::sample(int texture, const Vec2f& uv, const Vec2f& dx, const Vec2f& dy) const {
  const UvMap& map = uvMaps_[size_t(texture)];
  // Texture t runs down the image, v up the surface.
  if (map.identity) return textures_->sample(texture, uv.x, 1.0f - uv.y, dx.x, -dx.y, dy.x, -dy.y);
  // The footprint's steps go through the map's linear part.
  const Vec2f mapped(map.uu * uv.x + map.uv * uv.y + map.u0, map.vu * uv.x + map.vv * uv.y + map.v0);
  const Vec2f mdx(map.uu * dx.x + map.uv * dx.y, map.vu * dx.x + map.vv * dx.y);
  const Vec2f mdy(map.uu * dy.x + map.uv * dy.y, map.vu * dy.x + map.vv * dy.y);
  return textures_->sample(texture, mapped.x, 1.0f - mapped.y, mdx.x, -mdx.y, mdy.x, -mdy.y);
}

// The shading normal through the material's normal map, then its bump map, kept on the
// viewer's side of the surface. The tangent frame is dp/du and dp/dv made orthonormal about n.
void SurfaceMaterials::bendNormal(SurfaceHit& hit, const Material& material, const Vec2f& dx, const Vec2f& dy) const {
  Vec3f n = hit.shadingNormal;
  auto tangentFrame = [&](const Vec3f& dpdu, const Vec3f& dpdv, Vec3f& t, Vec3f& b) {
    t = dpdu - n * dot(n, dpdu);
    const float lt = length(t);
    if (!(lt > 0)) return false;
    t = t / lt;
    b = dpdv - n * dot(n, dpdv) - t * dot(t, dpdv);
    const float lb = length(b);
    if (!(lb > 0)) return false;
    b = b / lb;
    return true;
  };
  if (material.normalTexture >= 0) {
    // The map's frame follows the texture's axes: under a UV transform those are dp/du' and
    // dp/dv', [dp/du' dp/dv'] = [dp/du dp/dv]·L⁻¹ for the map's linear part L.
    Vec3f dpdu = hit.dpdu, dpdv = hit.dpdv;
    if (const UvMap& map = uvMaps_[size_t(material.normalTexture)]; !map.identity) {
      const float det = map.uu * map.vv - map.uv * map.vu;
      if (det != 0) {
        dpdu = (map.vv * hit.dpdu - map.vu * hit.dpdv) / det;
        dpdv = (map.uu * hit.dpdv - map.uv * hit.dpdu) / det;
      }
    }
    Vec3f t, b;
    if (tangentFrame(dpdu, dpdv, t, b)) {
      const Vec3f m = 2.0f * sample(material.normalTexture, hit.uv, dx, dy) - Vec3f(1.0f);
      const Vec3f bent = m.x * t + m.y * b + m.z * n;
      if (length(bent) > 0) n = normalize(bent);
    }
  }
  if (material.bumpTexture >= 0) {
    // p' = p + scale·h(u, v)·n, so dp'/du ≈ dp/du + scale·(∂h/∂u)·n (n's own change left out),
    // with ∂h/∂u by central differences half a footprint wide (pbrt's choice), at least 1/4096.
    const float du = std::fmax(1.0f / 4096, 0.5f * (std::fabs(dx.x) + std::fabs(dy.x)));
    const float dv = std::fmax(1.0f / 4096, 0.5f * (std::fabs(dx.y) + std::fabs(dy.y)));
    auto height = [&](float u, float v) { return sample(material.bumpTexture, Vec2f(u, v), dx, dy).x; };
    const float dhdu = (height(hit.uv.x + du, hit.uv.y) - height(hit.uv.x - du, hit.uv.y)) / (2 * du);
    const float dhdv = (height(hit.uv.x, hit.uv.y + dv) - height(hit.uv.x, hit.uv.y - dv)) / (2 * dv);
    const Vec3f pu = hit.dpdu + (material.bumpScale * dhdu) * n, pv = hit.dpdv + (material.bumpScale * dhdv) * n;
    Vec3f bent = cross(pu, pv);
    if (length(bent) > 0) {
      bent = normalize(bent);
      n = dot(bent, n) < 0 ? -bent : bent;
    }
  }
  if (dot(n, hit.geometricNormal) < 0) n = n - hit.geometricNormal * (1.001f * dot(n, hit.geometricNormal));
  hit.shadingNormal = normalize(n);
}

}  // namespace geri::detail
