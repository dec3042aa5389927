#include "object_light.h"

#include <algorithm>
#include <cmath>

namespace geri::detail {

namespace {

float meanOf(const Vec3f& c) { return (c.x + c.y + c.z) / 3.0f; }

}  // namespace

ObjectLight::ObjectLight(const Scene& scene, const FrameState& state, const Light& light) {
  const Object& object = scene.objects[size_t(light.object)];
  const Transform& world = state.worldFromObject[size_t(light.object)];
  if (object.kind == ShapeKind::Sphere) {
    isSphere_ = true;
    sphere_.type = LightType::Sphere;
    sphere_.position = world.applyToPoint(Vec3f(0.0f));
    sphere_.radius = object.radius * float(std::cbrt(std::fabs(world.determinant3x3())));
    sphere_.intensity = state.materials[size_t(object.material)].emission;
    return;
  }
  // A still object's mesh is in world space already; a moving one's in its own.
  const bool objectSpace = object.moves();
  const TriangleMesh& mesh = object.mesh;
  float sum = 0;
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    const Vec3f emission = state.materials[size_t(mesh.triangleMaterials[t])].emission;
    if (!(meanOf(emission) > 0)) continue;
    Vec3f a = mesh.positions[mesh.triangles[3 * t]], b = mesh.positions[mesh.triangles[3 * t + 1]],
          c = mesh.positions[mesh.triangles[3 * t + 2]];
    if (objectSpace) a = world.applyToPoint(a), b = world.applyToPoint(b), c = world.applyToPoint(c);
    const float area = 0.5f * length(cross(b - a, c - a));
    if (!(area > 0)) continue;
    triangles_.push_back({a, b - a, c - a, emission});
    sum += area * meanOf(emission);
    cumulative_.push_back(sum);
  }
}

LightSample ObjectLight::sample(const Vec3f& p, float u, float v) const {
  if (isSphere_) return sampleAreaLight(sphere_, p, u, v);
  LightSample s;
  s.intensity = Vec3f(0.0f);
  s.distance = 0;
  s.toLight = Vec3f(0, 1, 0);
  if (triangles_.empty()) return s;
  const float total = cumulative_.back();
  const float x = u * total;
  const size_t i = std::min(size_t(std::upper_bound(cumulative_.begin(), cumulative_.end(), x) - cumulative_.begin()),
                            triangles_.size() - 1);
  const float below = i == 0 ? 0.0f : cumulative_[i - 1];
  const float weight = cumulative_[i] - below;
  const float w = std::clamp((x - below) / weight, 0.0f, 1.0f);  // u's rest, uniform in [0, 1]
  // A point uniform on the triangle (the square-root map).
  const Triangle& t = triangles_[i];
  const float r = std::sqrt(w);
  const Vec3f q = t.corner + (r * (1.0f - v)) * t.edge1 + (r * v) * t.edge2;
  const Vec3f d = q - p;
  const float distance2 = dot(d, d);
  if (!(distance2 > 0)) return s;
  s.distance = std::sqrt(distance2);
  s.toLight = d / s.distance;
  const Vec3f doubleAreaNormal = cross(t.edge1, t.edge2);
  const float area = 0.5f * length(doubleAreaNormal);
  const float cosLight = std::fabs(dot(doubleAreaNormal, s.toLight)) / (2.0f * area);
  // pdf per unit area = (weight / total) / area.
  s.intensity = t.emission * (cosLight * total * area / (weight * distance2));
  return s;
}

}  // namespace geri::detail
