#include "surface_hit.h"

#include <cmath>

namespace geri::detail {

void surfaceAt(const EmbreeScene& embree, const RTCRayHit& rh, Vec3f origin, Vec3f direction, float time,
               SurfaceHit& hit) {
  const GeometryRecord& record = embree.geometry(rh.hit);
  // The fields not every kind of surface sets, as a fresh SurfaceHit has them.
  hit.triangle = nullptr;
  hit.u = hit.v = 0;
  hit.hasUv = false;
  hit.uv = Vec2f{0, 0};
  hit.dpdu = hit.dpdv = Vec3f{0, 0, 0};
  hit.worldFromObject.reset();
  const Vec3f worldDirection = direction;
  // A moving object's hit is found in its own space and carried out to the world.
  if (record.instanced()) {
    hit.worldFromObject = record.worldFromObjectAt(time);
    const Transform objectFromWorld = record.objectFromWorldAt(*hit.worldFromObject);
    origin = objectFromWorld.applyToPoint(origin);
    direction = objectFromWorld.applyToVector(direction);
  }
  hit.objectIndex = record.objectIndex;
  const Object& object = *record.object;
  hit.hasColor = false;  // meshes with vertex colours set it below
  if (record.sphere) {
    const SphereData& s = *record.sphere;
    // Re-project onto the exact surface: the hit is then as accurate as a parametric point.
    Vec3f q = s.objectFromWorld.applyToPoint(origin + rh.ray.tfar * direction);
    q = q * (s.radius / length(q));
    hit.position = s.worldFromObject.applyToPoint(q);
    hit.geometricNormal = normalize(s.worldFromObject.applyToNormal(q));
    hit.shadingNormal = hit.geometricNormal;
    hit.material = object.material;
    // Longitude u (0 at −x, growing towards +z... once round) and colatitude v from +y, both 0..1.
    const float r = s.radius, cosTheta = std::fmax(-1.0f, std::fmin(1.0f, q.y / r));
    const float theta = std::acos(cosTheta), sinTheta = std::sin(theta);
    const float phi = std::atan2(q.z, q.x);
    hit.hasUv = true;
    hit.uv = {phi / (2.0f * float(M_PI)) + 0.5f, theta / float(M_PI)};
    const Vec3f dqdu = (2.0f * float(M_PI)) * Vec3f(-q.z, 0.0f, q.x);
    const Vec3f dqdv = float(M_PI) * Vec3f(r * cosTheta * std::cos(phi), -r * sinTheta, r * cosTheta * std::sin(phi));
    hit.dpdu = s.worldFromObject.applyToVector(dqdu);
    hit.dpdv = s.worldFromObject.applyToVector(dqdv);
  } else if (object.kind == ShapeKind::Curve) {
    // Embree gives the tube's surface normal at the hit (in the curve's own space).
    hit.position = origin + rh.ray.tfar * direction;
    const Vec3f ng(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    hit.geometricNormal = length(ng) > 0 ? normalize(ng) : -normalize(direction);
    hit.shadingNormal = hit.geometricNormal;
    hit.material = object.material;
  } else {
    const TriangleMesh& mesh = object.mesh;
    const uint32_t* tri = &mesh.triangles[size_t(rh.hit.primID) * 3];
    const Vec3f& p0 = mesh.positions[tri[0]];
    const Vec3f& p1 = mesh.positions[tri[1]];
    const Vec3f& p2 = mesh.positions[tri[2]];
    const float u = rh.hit.u, v = rh.hit.v, w = 1.0f - u - v;
    hit.position = w * p0 + u * p1 + v * p2;
    const Vec3f ng = cross(p1 - p0, p2 - p0);
    hit.geometricNormal = ng / length(ng);
    if (!mesh.normals.empty()) {
      const Vec3f n = w * mesh.normals[tri[0]] + u * mesh.normals[tri[1]] + v * mesh.normals[tri[2]];
      const float l = length(n);
      hit.shadingNormal = l > 0 ? n / l : hit.geometricNormal;
    } else {
      hit.shadingNormal = hit.geometricNormal;
    }
    hit.material = mesh.triangleMaterials[rh.hit.primID];
    hit.triangle = tri;
    hit.u = u;
    hit.v = v;
    if (!mesh.colors.empty()) {
      hit.hasColor = true;
      hit.color = w * mesh.colors[tri[0]] + u * mesh.colors[tri[1]] + v * mesh.colors[tri[2]];
    }
    if (!mesh.uvs.empty()) {
      const Vec2f& t0 = mesh.uvs[tri[0]];
      const Vec2f& t1 = mesh.uvs[tri[1]];
      const Vec2f& t2 = mesh.uvs[tri[2]];
      hit.hasUv = true;
      hit.uv = w * t0 + u * t1 + v * t2;
      // [p1 − p0, p2 − p0] = [dp/du, dp/dv]·[t1 − t0, t2 − t0]
      const Vec2f a = t1 - t0, b = t2 - t0;
      const float det = a.x * b.y - a.y * b.x;
      if (std::fabs(det) > 1e-20f) {
        const Vec3f e1 = p1 - p0, e2 = p2 - p0;
        hit.dpdu = (b.y * e1 - a.y * e2) / det;
        hit.dpdv = (a.x * e2 - b.x * e1) / det;
      }
    }
  }
  if (hit.worldFromObject) {
    const Transform& w = *hit.worldFromObject;
    hit.position = w.applyToPoint(hit.position);
    hit.geometricNormal = normalize(w.applyToNormal(hit.geometricNormal));
    hit.shadingNormal = normalize(w.applyToNormal(hit.shadingNormal));
    hit.dpdu = w.applyToVector(hit.dpdu);
    hit.dpdv = w.applyToVector(hit.dpdv);
  }
  // Two-sided shading: turn the frame towards the viewer.
  hit.frontFace = dot(hit.geometricNormal, worldDirection) <= 0;
  if (!hit.frontFace) hit.geometricNormal = -hit.geometricNormal;
  if (dot(hit.shadingNormal, hit.geometricNormal) < 0) hit.shadingNormal = -hit.shadingNormal;
}

}  // namespace geri::detail
