// Private to the renderer: what a ray hit, in world space and ready for shading, and the rays
// traced to find it.
#pragma once

#include "embree_scene.h"
#include "geri/core/transform.h"
#include "geri/core/vec.h"
#include "geri/scene/scene.h"

#include <embree3/rtcore.h>

#include <cstdint>
#include <optional>

namespace geri::detail {

// Component c of attribute a at barycentric (u, v) of triangle tri.
inline float interpolate(const VertexAttribute& a, const uint32_t* tri, float u, float v, int c) {
  const size_t k = size_t(a.components);
  return (1.0f - u - v) * a.values[k * tri[0] + c] + u * a.values[k * tri[1] + c] + v * a.values[k * tri[2] + c];
}

struct SurfaceHit {
  Vec3f position;
  Vec3f geometricNormal;  // unit, facing the incoming ray
  Vec3f shadingNormal;    // unit, same hemisphere as geometricNormal
  int material;
  int objectIndex;
  const uint32_t* triangle = nullptr;  // meshes: the hit triangle's vertex indices
  float u = 0, v = 0;                  // ... and the barycentric coordinates of the hit
  bool frontFace = true;  // the ray arrived from the side the surface faces (outside a closed object)
  bool hasUv = false;     // texture coordinates: meshes with UVs, spheres
  Vec2f uv{0, 0};
  bool hasColor = false;  // meshes with vertex colours: kd and ka are multiplied by `color`
  Vec3f color{1, 1, 1};   // linear RGB, interpolated over the triangle
  Vec3f dpdu{0, 0, 0}, dpdv{0, 0, 0};  // the surface's derivatives by u and v (zero if degenerate)
  std::optional<Transform> worldFromObject;  // a moving object's placement at the ray's time
};

// A ray's time within the frame's shutter, 0 to 1 (Embree's time), shared by all the rays of
// one camera sample; and the intersection context they are traced with.
struct TraceContext {
  RTCIntersectContext rtc;
  float time = 0;
};

inline RTCRayHit makeRay(const Vec3f& origin, const Vec3f& direction, float tfar, float time) {
  RTCRayHit rh;
  rh.ray.org_x = origin.x; rh.ray.org_y = origin.y; rh.ray.org_z = origin.z;
  rh.ray.dir_x = direction.x; rh.ray.dir_y = direction.y; rh.ray.dir_z = direction.z;
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = tfar;
  rh.ray.time = time;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

// The surface that `rh` (traced from `origin` along `direction` at `time`) hit, in world space:
// position, normals facing the ray, material, texture coordinates and their derivatives; every
// field of `hit` is set. Filled in place: a hit is some hundred bytes, built once per ray.
void surfaceAt(const EmbreeScene& embree, const RTCRayHit& rh, Vec3f origin, Vec3f direction, float time,
               SurfaceHit& hit);

}  // namespace geri::detail
