#include "embree_scene.h"

#include "geri/core/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace geri::detail {

namespace {

void recordDeviceError(void* userPtr, RTCError code, const char* message) {
  auto* error = static_cast<std::string*>(userPtr);
  if (error->empty()) error->assign("Embree error " + std::to_string(int(code)) + ": " + (message ? message : ""));
}

// Exact spheres as Embree user geometry: intersected in object space, where the surface is
// |q| = r, so any affine worldFromObject (ellipsoids included) stays exact.
void sphereBounds(const RTCBoundsFunctionArguments* args) {
  const auto* s = static_cast<const SphereData*>(args->geometryUserPtr);
  Vec3f lo(INFINITY), hi(-INFINITY);
  for (int c = 0; c < 8; ++c) {
    const Vec3f corner((c & 1) ? s->radius : -s->radius, (c & 2) ? s->radius : -s->radius,
                       (c & 4) ? s->radius : -s->radius);
    const Vec3f w = s->worldFromObject.applyToPoint(corner);
    lo = min(lo, w);
    hi = max(hi, w);
  }
  RTCBounds* b = args->bounds_o;
  b->lower_x = lo.x; b->lower_y = lo.y; b->lower_z = lo.z;
  b->upper_x = hi.x; b->upper_y = hi.y; b->upper_z = hi.z;
}

// The nearest root of |o + t·d| = r within (tnear, tfar), in double precision with the
// numerically stable form of the quadratic; returns false when there is none.
bool intersectSphere(const SphereData& s, const Vec3f& worldOrigin, const Vec3f& worldDirection, float tnear,
                     float tfar, float& tHit, Vec3f& objectHit) {
  const Vec3f o = s.objectFromWorld.applyToPoint(worldOrigin);
  const Vec3f d = s.objectFromWorld.applyToVector(worldDirection);
  const double ox = o.x, oy = o.y, oz = o.z, dx = d.x, dy = d.y, dz = d.z;
  const double a = dx * dx + dy * dy + dz * dz;
  const double b = ox * dx + oy * dy + oz * dz;  // half of the linear coefficient
  // Discriminant from the perpendicular distance to the centre (Haines et al. 2019,
  // "Precision improvements for ray/sphere intersection", Ray Tracing Gems ch. 7).
  const double px = ox - dx * b / a, py = oy - dy * b / a, pz = oz - dz * b / a;
  const double r2 = double(s.radius) * s.radius;
  const double disc = a * (r2 - (px * px + py * py + pz * pz));
  if (disc < 0) return false;
  const double q = -b - std::copysign(std::sqrt(disc), b);
  const double c = ox * ox + oy * oy + oz * oz - r2;
  double t0 = q / a, t1 = c / q;
  if (t0 > t1) std::swap(t0, t1);
  double t = t0;
  if (!(t > tnear && t < tfar)) {
    t = t1;
    if (!(t > tnear && t < tfar)) return false;
  }
  tHit = float(t);
  objectHit = Vec3f(float(ox + t * dx), float(oy + t * dy), float(oz + t * dz));
  return true;
}

void sphereIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto* s = static_cast<const SphereData*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    RTCRayHitN* rayhit = args->rayhit;
    RTCRayN* ray = RTCRayHitN_RayN(rayhit, args->N);
    RTCHitN* hit = RTCRayHitN_HitN(rayhit, args->N);
    const Vec3f o(RTCRayN_org_x(ray, args->N, i), RTCRayN_org_y(ray, args->N, i), RTCRayN_org_z(ray, args->N, i));
    const Vec3f d(RTCRayN_dir_x(ray, args->N, i), RTCRayN_dir_y(ray, args->N, i), RTCRayN_dir_z(ray, args->N, i));
    float t;
    Vec3f q;
    if (!intersectSphere(*s, o, d, RTCRayN_tnear(ray, args->N, i), RTCRayN_tfar(ray, args->N, i), t, q)) continue;
    const Vec3f ng = s->worldFromObject.applyToNormal(q);
    RTCRayN_tfar(ray, args->N, i) = t;
    RTCHitN_Ng_x(hit, args->N, i) = ng.x;
    RTCHitN_Ng_y(hit, args->N, i) = ng.y;
    RTCHitN_Ng_z(hit, args->N, i) = ng.z;
    RTCHitN_u(hit, args->N, i) = 0.0f;
    RTCHitN_v(hit, args->N, i) = 0.0f;
    RTCHitN_primID(hit, args->N, i) = args->primID;
    RTCHitN_geomID(hit, args->N, i) = args->geomID;
    RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
  }
}

void sphereOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto* s = static_cast<const SphereData*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    RTCRayN* ray = args->ray;
    const Vec3f o(RTCRayN_org_x(ray, args->N, i), RTCRayN_org_y(ray, args->N, i), RTCRayN_org_z(ray, args->N, i));
    const Vec3f d(RTCRayN_dir_x(ray, args->N, i), RTCRayN_dir_y(ray, args->N, i), RTCRayN_dir_z(ray, args->N, i));
    float t;
    Vec3f q;
    if (intersectSphere(*s, o, d, RTCRayN_tnear(ray, args->N, i), RTCRayN_tfar(ray, args->N, i), t, q))
      RTCRayN_tfar(ray, args->N, i) = -INFINITY;
  }
}

}  // namespace

Transform GeometryRecord::worldFromObjectAt(float time) const {
  if (steps.size() == 1) return steps[0];
  const float f = std::fmin(std::fmax(time, 0.0f), 1.0f) * float(steps.size() - 1);
  const size_t i = std::min(steps.size() - 2, size_t(f));
  const double s = double(f) - double(i);
  std::array<double, 16> m;
  for (size_t k = 0; k < 16; ++k) m[k] = (1 - s) * steps[i].rowMajor()[k] + s * steps[i + 1].rowMajor()[k];
  return Transform(m);
}

bool compactLayout(const Scene& scene) {
  switch (scene.render.bvh) {
    case RenderSettings::BvhLayout::Fast: return false;
    case RenderSettings::BvhLayout::Compact: return true;
    case RenderSettings::BvhLayout::Auto: break;
  }
  size_t triangles = 0;
  for (const Object& o : scene.objects) triangles += o.mesh.triangleCount();
  return triangles >= RenderSettings::kCompactBvhTriangles;
}

EmbreeScene::EmbreeScene(const Scene& scene, int threads, int timeSteps) : timeSteps_(std::max(1, timeSteps)) {
  const std::string config = "threads=" + std::to_string(threads > 0 ? threads : 0);
  device_.reset(rtcNewDevice(config.c_str()));
  if (!device_) throw RuntimeError("cannot create the Embree device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(device_.get(), recordDeviceError, &error_);
  compact_ = compactLayout(scene);
  auto newScene = [&] {
    std::unique_ptr<RTCSceneTy, SceneRelease> s(rtcNewScene(device_.get()));
    throwIfFailed("creating a scene");
    rtcSetSceneBuildQuality(s.get(), RTC_BUILD_QUALITY_MEDIUM);
    if (compact_) rtcSetSceneFlags(s.get(), RTC_SCENE_FLAG_COMPACT);
    return s;
  };
  top_ = newScene();

  // Reserve first: records hold pointers into spheres_.
  size_t sphereCount = 0;
  bool animated = false;
  for (const Object& o : scene.objects) {
    sphereCount += o.kind == ShapeKind::Sphere;
    animated = animated || o.moves();
  }
  spheres_.reserve(sphereCount);
  records_.resize(scene.objects.size());
  instances_.assign(scene.objects.size(), nullptr);
  RTCScene still = top_.get();
  if (animated) {
    children_.push_back(newScene());
    still = children_.back().get();
  }

  Vec3f lo(INFINITY), hi(-INFINITY);
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& object = scene.objects[i];
    // A moving object's geometry sits in its own scene, in object space, at ID 0.
    const Transform placed = object.moves() ? Transform() : object.worldFromObject;
    const unsigned geomID = object.moves() ? 0u : unsigned(i);
    RTCGeometry geometry;
    if (object.kind == ShapeKind::Sphere) {
      spheres_.push_back({placed, placed.inverse(), object.radius, geomID});
      SphereData* s = &spheres_.back();
      geometry = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_USER);
      rtcSetGeometryUserPrimitiveCount(geometry, 1);
      rtcSetGeometryUserData(geometry, s);
      rtcSetGeometryBoundsFunction(geometry, sphereBounds, nullptr);
      rtcSetGeometryIntersectFunction(geometry, sphereIntersect);
      rtcSetGeometryOccludedFunction(geometry, sphereOccluded);
      records_[i].sphere = s;
      for (int c = 0; c < 8 && !object.moves(); ++c) {
        const float r = object.radius;
        const Vec3f w = placed.applyToPoint({(c & 1) ? r : -r, (c & 2) ? r : -r, (c & 4) ? r : -r});
        lo = min(lo, w);
        hi = max(hi, w);
      }
    } else if (object.kind == ShapeKind::Curve) {
      // Embree's round Bézier curves: a tube of varying radius, intersected without tessellation.
      const size_t points = object.curveControls.size() / 4, segments = (points - 1) / 3;
      geometry = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_ROUND_BEZIER_CURVE);
      auto* vertices = static_cast<float*>(
          rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), points));
      auto* starts = static_cast<uint32_t*>(
          rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(uint32_t), segments));
      throwIfFailed("allocating curve buffers");
      std::memcpy(vertices, object.curveControls.data(), object.curveControls.size() * sizeof(float));
      for (size_t k = 0; k < segments; ++k) starts[k] = uint32_t(3 * k);
      for (size_t k = 0; k < points && !object.moves(); ++k) {
        const float* c = &object.curveControls[4 * k];
        lo = min(lo, Vec3f(c[0] - c[3], c[1] - c[3], c[2] - c[3]));
        hi = max(hi, Vec3f(c[0] + c[3], c[1] + c[3], c[2] + c[3]));
      }
    } else {
      const TriangleMesh& mesh = object.mesh;
      geometry = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
          geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.positions.size()));
      // The triangles are Embree's index buffer as they are (12 bytes a triangle not copied; the
      // scene outlives this structure, as records_' object pointers already require). The
      // vertices are copied: a shared vertex buffer must be readable 16 bytes at a time at its
      // last element, which the mesh's array does not promise.
      if (mesh.triangleCount() > 0)
        rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.triangles.data(), 0,
                                   3 * sizeof(uint32_t), mesh.triangleCount());
      else
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), 0);
      throwIfFailed("allocating geometry buffers");
      std::memcpy(vertices, mesh.positions.data(), mesh.positions.size() * sizeof(Vec3f));
      for (size_t k = 0; k < mesh.positions.size() && !object.moves(); ++k) {
        lo = min(lo, mesh.positions[k]);
        hi = max(hi, mesh.positions[k]);
      }
    }
    records_[i].objectIndex = int(i);
    records_[i].object = &object;
    rtcCommitGeometry(geometry);
    if (!object.moves()) {
      rtcAttachGeometryByID(still, geometry, geomID);
      rtcReleaseGeometry(geometry);
      throwIfFailed("creating geometry");
      continue;
    }
    children_.push_back(newScene());
    RTCScene own = children_.back().get();
    rtcAttachGeometryByID(own, geometry, 0);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(own);  // the object's BVH: built once, whatever the frames
    throwIfFailed("building an object's acceleration structure");
    RTCGeometry instance = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(instance, own);
    rtcSetGeometryTimeStepCount(instance, unsigned(timeSteps_));
    rtcAttachGeometryByID(top_.get(), instance, unsigned(i));
    rtcReleaseGeometry(instance);  // the top scene keeps it
    instances_[i] = instance;
    records_[i].setSteps(std::vector<Transform>(size_t(timeSteps_), object.worldFromObject));
    throwIfFailed("creating an instance");
  }
  if (animated) {
    rtcCommitScene(still);
    throwIfFailed("building the acceleration structure");
    RTCGeometry instance = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(instance, still);
    const float identity[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, identity);
    rtcCommitGeometry(instance);
    stillInstance_ = unsigned(scene.objects.size());
    rtcAttachGeometryByID(top_.get(), instance, stillInstance_);
    rtcReleaseGeometry(instance);
    throwIfFailed("creating an instance");
    // The top level is built by place(), once the moving objects have their transforms.
  } else {
    rtcCommitScene(top_.get());
    throwIfFailed("building the acceleration structure");
  }
  if (!scene.objects.empty() && lo.x <= hi.x) extent_ = std::fmax(length(hi - lo), 1e-30f);
}

void EmbreeScene::place(const std::vector<std::vector<Transform>>& steps) {
  bool any = false;
  for (size_t i = 0; i < instances_.size(); ++i) {
    if (!instances_[i]) continue;
    any = true;
    if (steps[i].size() != size_t(timeSteps_)) throw RuntimeError("place(): wrong number of time steps");
    for (size_t k = 0; k < steps[i].size(); ++k) {
      const auto& m = steps[i][k].rowMajor();
      float rowMajor[12];
      for (int e = 0; e < 12; ++e) rowMajor[e] = float(m[size_t(e)]);
      rtcSetGeometryTransform(instances_[i], unsigned(k), RTC_FORMAT_FLOAT3X4_ROW_MAJOR, rowMajor);
    }
    rtcCommitGeometry(instances_[i]);
    records_[i].setSteps(steps[i]);
  }
  if (!any) return;
  rtcCommitScene(top_.get());
  throwIfFailed("building the top-level acceleration structure");
}

void EmbreeScene::throwIfFailed(const char* during) {
  if (!error_.empty()) throw RuntimeError(std::string(during) + ": " + error_);
}

}  // namespace geri::detail
