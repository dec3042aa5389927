#include "geri/renderer/render.h"

#include "embree_scene.h"
#include "object_light.h"
#include "geri/core/error.h"
#include "geri/renderer/camera.h"
#include "geri/renderer/phong.h"
#include "geri/renderer/ray_offset.h"
#include "geri/scene/frame.h"
#include "sampling.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>

namespace geri {

std::vector<std::string> aovChannels(const Scene& scene, const std::string& aov) {
  if (aov == "Z") return {"Z"};
  if (aov == "N") return {"N.X", "N.Y", "N.Z"};
  if (aov == "albedo") return {"albedo.R", "albedo.G", "albedo.B"};
  if (aov == "objectId") return {"objectId"};
  for (const Object& object : scene.objects) {
    for (const VertexAttribute& a : object.mesh.vertexAttributes) {
      if (a.name != aov) continue;
      if (a.components == 1) return {aov};
      std::vector<std::string> channels;
      for (int c = 0; c < a.components; ++c) channels.push_back(aov + "." + "XYZW"[std::min(c, 3)]);
      return channels;
    }
  }
  return {};
}

namespace detail {

float filterOffset(PixelFilter filter, float u) {
  switch (filter) {
    case PixelFilter::Box:
      return u - 0.5f;
    case PixelFilter::Tent:  // radius 1: inverse of the tent's CDF
      return u < 0.5f ? std::sqrt(2.0f * u) - 1.0f : 1.0f - std::sqrt(2.0f - 2.0f * u);
    case PixelFilter::Gaussian: {
      // sigma 0.5 px truncated at 1.5 px: the inverse CDF tabulated once, interpolated linearly.
      constexpr int kTable = 1024;
      constexpr float kRadius = 1.5f, kSigma = 0.5f;
      static const std::array<float, kTable + 1> inverseCdf = [] {
        std::array<float, kTable + 1> table{};
        auto cdf = [](double x) { return 0.5 * (1.0 + std::erf(x / (kSigma * std::sqrt(2.0)))); };
        const double lo = cdf(-kRadius), hi = cdf(kRadius);
        for (int i = 0; i <= kTable; ++i) {
          const double target = lo + (hi - lo) * double(i) / kTable;
          double a = -kRadius, b = kRadius;
          for (int it = 0; it < 60; ++it) {
            const double mid = 0.5 * (a + b);
            (cdf(mid) < target ? a : b) = mid;
          }
          table[size_t(i)] = float(0.5 * (a + b));
        }
        return table;
      }();
      const float x = u * kTable;
      const int i = std::min(int(x), kTable - 1);
      const float f = x - float(i);
      return inverseCdf[size_t(i)] * (1.0f - f) + inverseCdf[size_t(i) + 1] * f;
    }
  }
  return 0.0f;
}

}  // namespace detail

namespace {

constexpr int kTileSize = 32;

// The channel layout of the output image, as offsets into one pixel.
struct ChannelLayout {
  int z = -1, normal = -1, albedo = -1, objectId = -1;
  struct Attribute {
    std::string name;
    int offset, components;
  };
  std::vector<Attribute> attributes;  // AOVs of mesh attributes, in request order
  int count = 4;
};

// Per object, the mesh attributes the render reads: those of the attribute AOVs (null where the
// object has none, which reads as 0) and those of its false-colour materials, by material.
struct ObjectAttributes {
  std::vector<const VertexAttribute*> aovs;
  std::vector<const VertexAttribute*> visualized;  // per scene material; null unless it visualizes
};

std::vector<ObjectAttributes> gatherAttributes(const Scene& scene, const ChannelLayout& layout) {
  std::vector<ObjectAttributes> out(scene.objects.size());
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    auto find = [&](const std::string& name) -> const VertexAttribute* {
      for (const VertexAttribute& a : scene.objects[o].mesh.vertexAttributes)
        if (a.name == name) return &a;
      return nullptr;
    };
    for (const auto& channel : layout.attributes) out[o].aovs.push_back(find(channel.name));
    out[o].visualized.assign(scene.materials.size(), nullptr);
    for (size_t m = 0; m < scene.materials.size(); ++m) {
      const std::string& name = scene.materials[m].visualize.attribute;
      if (!name.empty()) out[o].visualized[m] = find(name);
    }
  }
  return out;
}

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
  Vec3f dpdu{0, 0, 0}, dpdv{0, 0, 0};  // the surface's derivatives by u and v (zero if degenerate)
  std::optional<Transform> worldFromObject;  // a moving object's placement at the ray's time
};

// A ray's time within the frame's shutter, 0 to 1 (Embree's time), shared by all the rays of
// one camera sample; and the intersection context they are traced with.
struct TraceContext {
  RTCIntersectContext rtc;
  float time = 0;
};

SurfaceHit surfaceAt(const detail::EmbreeScene& embree, const RTCRayHit& rh, Vec3f origin, Vec3f direction,
                     float time) {
  const detail::GeometryRecord& record = embree.geometry(rh.hit);
  SurfaceHit hit;
  const Vec3f worldDirection = direction;
  // A moving object's hit is found in its own space and carried out to the world.
  if (record.instanced()) {
    hit.worldFromObject = record.worldFromObjectAt(time);
    const Transform objectFromWorld = hit.worldFromObject->inverse();
    origin = objectFromWorld.applyToPoint(origin);
    direction = objectFromWorld.applyToVector(direction);
  }
  hit.objectIndex = record.objectIndex;
  const Object& object = *record.object;
  if (record.sphere) {
    const detail::SphereData& s = *record.sphere;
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
  return hit;
}

RTCRayHit makeRay(const Vec3f& origin, const Vec3f& direction, float tfar, float time) {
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

// Schlick's (1994) approximation of the Fresnel reflectance of a dielectric interface with
// relative index `ior`, from the cosine of the angle on the optically thinner side.
inline float schlickFresnel(float ior, float cosThinSide) {
  const float r0 = ((ior - 1.0f) / (ior + 1.0f)) * ((ior - 1.0f) / (ior + 1.0f));
  const float m = 1.0f - std::fmin(1.0f, std::fmax(0.0f, cosThinSide));
  return r0 + (1.0f - r0) * m * m * m * m * m;
}

// The key of a pixel's lens-sample pattern, from that of its film samples.
inline uint32_t lensPattern(uint32_t pattern) { return pattern * 0x9e3779b9u + 0x7f4a7c15u; }
// ... and of its time samples under motion blur.
inline uint32_t timePattern(uint32_t pattern) { return pattern * 0x85ebca6bu + 0x165667b1u; }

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

// Bounds the surfaces a shadow ray passes through before it counts as blocked.
constexpr int kMaxShadowCrossings = 64;

class TileRenderer {
 public:
  TileRenderer(const Scene& scene, const FrameState& state, int frame, const detail::EmbreeScene& embree,
               const ChannelLayout& layout, Image& image, std::atomic<size_t>& shadowRays,
               const TextureSampler* textures)
      : scene_(scene),
        state_(state),
        embree_(embree),
        layout_(layout),
        attributes_(gatherAttributes(scene, layout)),
        image_(image),
        camera_(state.camera, scene.render.width, scene.render.height),
        grid_(uint32_t(scene.render.spp)),
        lightGrid_(uint32_t(scene.render.lightSamples)),
        shadowRays_(shadowRays),
        textures_(textures) {
    for (const Material& m : state.materials) anyTransmits_ = anyTransmits_ || m.transmits();
    for (const Light& l : state.lights) {
      anyAreaLight_ = anyAreaLight_ || l.isArea();
      objectLights_.emplace_back();
      if (l.type == LightType::Object) objectLights_.back().emplace(scene, state, l);
    }
    // Each frame its own noise (frame 0 keeps the scene's seed), the same however it is reached.
    seed_ = scene.render.seed + uint64_t(frame) * 0x9e3779b97f4a7c15ull;
    const RenderSettings& rs = scene.render;
    motionBlur_ = rs.motionBlur() && scene.animated();
    cameraMoves_ = motionBlur_ && scene.cameraMotion.animated();
    shutterOpenSeconds_ = frameTime(rs, frame) + double(rs.shutterOpen) / rs.fps;
    shutterSeconds_ = double(rs.shutterClose - rs.shutterOpen) / rs.fps;
  }

  // Samples whose radiance came out NaN or infinite: left out of their pixels, counted, and the
  // first (in image order) remembered, so that nothing non-finite reaches the output.
  struct NonFinite {
    size_t samples = 0;
    int x = -1, y = -1;
    void add(int px, int py, size_t count) {
      if (count == 0) return;
      if (samples == 0 || py < y || (py == y && px < x)) x = px, y = py;
      samples += count;
    }
  };

  void renderTile(int x0, int y0, int x1, int y1, NonFinite& nonFinite, std::mutex& nonFiniteMutex) const {
    size_t shadowRays = 0;
    NonFinite tile;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) tile.add(x, y, renderPixel(x, y, shadowRays));
    shadowRays_ += shadowRays;  // once per tile: a shared counter per ray would cost more than the ray
    if (tile.samples) {
      std::lock_guard<std::mutex> lock(nonFiniteMutex);
      nonFinite.add(tile.x, tile.y, tile.samples);
    }
  }

 private:
  // Renders pixel (x, y) into the image; returns how many of its samples were not finite.
  size_t renderPixel(int x, int y, size_t& shadowRays) const {
    const RenderSettings& rs = scene_.render;
    const uint32_t pattern = detail::pixelPatternKey(seed_, uint32_t(x), uint32_t(y));
    Vec3f colour(0.0f), normalSum(0.0f), albedoSum(0.0f);
    float coverage = 0.0f;
    float nearestDepth = std::numeric_limits<float>::infinity();
    float objectId = 0.0f, objectIdDistance = std::numeric_limits<float>::infinity();
    Material falseColour;  // a false-colour material's Phong terms at the current hit
    size_t nonFinite = 0;
    float attributeSums[64] = {};  // the attribute AOVs' channels (aovChannelCount() checks the bound)
    TraceContext context;
    rtcInitIntersectContext(&context.rtc);

    for (uint32_t s = 0; s < grid_.count; ++s) {
      const Vec2f u = detail::cmjSample(s, grid_, pattern);
      const float dx = detail::filterOffset(rs.filter, u.x), dy = detail::filterOffset(rs.filter, u.y);
      // Under motion blur, the sample's moment in the shutter: stratified over the pixel's samples
      // (one axis of a third pattern), shared by every ray the sample spawns.
      const PerspectiveCamera* camera = &camera_;
      std::optional<PerspectiveCamera> movingCamera;
      if (motionBlur_) {
        context.time = detail::cmjSample(s, grid_, timePattern(pattern)).x;
        if (cameraMoves_) {
          movingCamera.emplace(cameraAt(scene_, shutterOpenSeconds_ + double(context.time) * shutterSeconds_),
                               rs.width, rs.height);
          camera = &*movingCamera;
        }
      }
      Vec3f origin, direction;
      if (camera->thinLens()) {
        // The lens point from a second stratified pattern of the same pixel, decorrelated from the
        // film positions by its own key, so both the film and the lens samples are stratified.
        const Vec2f lens = detail::cmjSample(s, grid_, lensPattern(pattern));
        camera->generateRay(float(x) + 0.5f + dx, float(y) + 0.5f + dy, lens.x, lens.y, origin, direction);
      } else {
        camera->generateRay(float(x) + 0.5f + dx, float(y) + 0.5f + dy, origin, direction);
      }

      RTCRayHit rh = makeRay(origin, direction, std::numeric_limits<float>::infinity(), context.time);
      rtcIntersect1(embree_.handle(), &context.rtc, &rh);

      // An area light in front of the surface (or the background) is what the sample sees: its
      // radiance, covering the pixel; the other channels see past it.
      if (Vec3f emitted; seesAreaLight(origin, direction, rh, emitted)) {
        colour += emitted;
        coverage += 1.0f;
        continue;
      }
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        colour += scene_.background;
        continue;
      }
      SurfaceHit hit = surfaceAt(embree_, rh, origin, direction, context.time);
      const ObjectAttributes& attributes = attributes_[size_t(hit.objectIndex)];
      const Material* material = &materialAt(hit, falseColour);
      const uint32_t sampleKey = uint32_t(detail::mixBits((uint64_t(pattern) << 32) | s));
      const Vec3f radiance = shadeSurface(hit, *material, direction, 0, sampleKey, context, shadowRays);
      if (std::isfinite(radiance.x) && std::isfinite(radiance.y) && std::isfinite(radiance.z)) colour += radiance;
      else ++nonFinite;
      coverage += 1.0f;
      normalSum += hit.shadingNormal;
      albedoSum += material->kd;
      for (size_t i = 0; i < layout_.attributes.size(); ++i) {
        const VertexAttribute* a = attributes.aovs[i];
        if (!a || !hit.triangle) continue;
        const auto& channel = layout_.attributes[i];
        float* sums = &attributeSums[channel.offset - 4];
        if (channel.components == 3 && hit.worldFromObject) {
          // A moving object's vectors are stored in its own space.
          const Vec3f v = hit.worldFromObject->applyToVector(Vec3f(interpolate(*a, hit.triangle, hit.u, hit.v, 0),
                                                                   interpolate(*a, hit.triangle, hit.u, hit.v, 1),
                                                                   interpolate(*a, hit.triangle, hit.u, hit.v, 2)));
          sums[0] += v.x, sums[1] += v.y, sums[2] += v.z;
          continue;
        }
        for (int c = 0; c < channel.components; ++c) sums[c] += interpolate(*a, hit.triangle, hit.u, hit.v, c);
      }
      nearestDepth = std::fmin(nearestDepth, camera->depth(hit.position));
      const float centreDistance = dx * dx + dy * dy;
      if (centreDistance < objectIdDistance) {
        objectIdDistance = centreDistance;
        objectId = float(hit.objectIndex + 1);
      }
    }

    const float inv = 1.0f / float(grid_.count);
    const float colourInv = nonFinite == 0 ? inv : nonFinite < grid_.count ? 1.0f / float(grid_.count - nonFinite) : 0.0f;
    float* out = &image_.pixels[(size_t(y) * size_t(image_.width) + size_t(x)) * size_t(layout_.count)];
    out[0] = colour.x * colourInv;
    out[1] = colour.y * colourInv;
    out[2] = colour.z * colourInv;
    out[3] = coverage * inv;
    if (layout_.z >= 0) out[layout_.z] = nearestDepth;
    if (layout_.normal >= 0) {
      out[layout_.normal] = normalSum.x * inv;
      out[layout_.normal + 1] = normalSum.y * inv;
      out[layout_.normal + 2] = normalSum.z * inv;
    }
    if (layout_.albedo >= 0) {
      out[layout_.albedo] = albedoSum.x * inv;
      out[layout_.albedo + 1] = albedoSum.y * inv;
      out[layout_.albedo + 2] = albedoSum.z * inv;
    }
    if (layout_.objectId >= 0) out[layout_.objectId] = objectId;
    for (const auto& channel : layout_.attributes) {
      for (int c = 0; c < channel.components; ++c) out[channel.offset + c] = attributeSums[channel.offset - 4 + c] * inv;
    }
    return nonFinite;
  }

  // The hit's material; for a false-colour or textured one, its shading terms at the hit, in
  // `scratch`.
  // A normal or bump texture bends hit.shadingNormal.
  const Material& materialAt(SurfaceHit& hit, Material& scratch) const {
    const Material& material = state_.materials[size_t(hit.material)];
    const VertexAttribute* shown = attributes_[size_t(hit.objectIndex)].visualized[size_t(hit.material)];
    if (!shown && !material.textured()) return material;
    if (!shown) return texturedAt(hit, material, scratch);
    const Visualization& vis = material.visualize;
    const float value = interpolate(*shown, hit.triangle, hit.u, hit.v, 0);
    copyShadingTerms(material, scratch);
    scratch.kd = colormapColour(vis.colormap, (value - vis.low) / (vis.high - vis.low));
    scratch.ka = scratch.kd;
    return scratch;
  }

  // A textured material's terms at the hit: kd and ka, ks, emission scaled by their textures at
  // the hit's UV (untextured where the surface has no UVs), filtered over the pixel's footprint.
  const Material& texturedAt(SurfaceHit& hit, const Material& material, Material& scratch) const {
    copyShadingTerms(material, scratch);
    if (!hit.hasUv) return scratch;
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
      const float scale = std::fmax(0.125f, 1.0f / std::sqrt(float(scene_.render.spp)));
      dpdx = (onPlane(fx + 1, fy) - hit.position) * scale;
      dpdy = (onPlane(fx, fy + 1) - hit.position) * scale;
    }
    // dp = du·dp/du + dv·dp/dv in the least-squares sense.
    const float uu = dot(hit.dpdu, hit.dpdu), uv = dot(hit.dpdu, hit.dpdv), vv = dot(hit.dpdv, hit.dpdv);
    const float det = uu * vv - uv * uv;
    Vec2f dx(0, 0), dy(0, 0);
    if (det > 1e-30f) {
      auto solve = [&](const Vec3f& dp) {
        const float bu = dot(dp, hit.dpdu), bv = dot(dp, hit.dpdv);
        return Vec2f((vv * bu - uv * bv) / det, (uu * bv - uv * bu) / det);
      };
      dx = solve(dpdx);
      dy = solve(dpdy);
    }
    // Texture t runs down the image, v up the surface.
    auto lookup = [&](int texture) {
      return textures_->sample(texture, hit.uv.x, 1.0f - hit.uv.y, dx.x, -dx.y, dy.x, -dy.y);
    };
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

  // The shading normal through the material's normal map, then its bump map, kept on the
  // viewer's side of the surface. The tangent frame is dp/du and dp/dv made orthonormal about n.
  void bendNormal(SurfaceHit& hit, const Material& material, const Vec2f& dx, const Vec2f& dy) const {
    Vec3f n = hit.shadingNormal;
    auto tangentFrame = [&](Vec3f& t, Vec3f& b) {
      t = hit.dpdu - n * dot(n, hit.dpdu);
      const float lt = length(t);
      if (!(lt > 0)) return false;
      t = t / lt;
      b = hit.dpdv - n * dot(n, hit.dpdv) - t * dot(t, hit.dpdv);
      const float lb = length(b);
      if (!(lb > 0)) return false;
      b = b / lb;
      return true;
    };
    if (material.normalTexture >= 0) {
      Vec3f t, b;
      if (tangentFrame(t, b)) {
        const Vec3f m = 2.0f * textures_->sample(material.normalTexture, hit.uv.x, 1.0f - hit.uv.y, dx.x, -dx.y, dy.x,
                                                 -dy.y) -
                        Vec3f(1.0f);
        const Vec3f bent = m.x * t + m.y * b + m.z * n;
        if (length(bent) > 0) n = normalize(bent);
      }
    }
    if (material.bumpTexture >= 0) {
      // p' = p + scale·h(u, v)·n, so dp'/du ≈ dp/du + scale·(∂h/∂u)·n (n's own change left out),
      // with ∂h/∂u by central differences half a footprint wide (pbrt's choice), at least 1/4096.
      const float du = std::fmax(1.0f / 4096, 0.5f * (std::fabs(dx.x) + std::fabs(dy.x)));
      const float dv = std::fmax(1.0f / 4096, 0.5f * (std::fabs(dx.y) + std::fabs(dy.y)));
      auto height = [&](float u, float v) {
        return textures_->sample(material.bumpTexture, u, 1.0f - v, dx.x, -dx.y, dy.x, -dy.y).x;
      };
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

  // Radiance towards the ray that arrived along `direction` at `hit`: the Phong terms, and at
  // depth < max_depth the reflected, refracted and passed-through rays (Whitted 1980).
  // `sampleKey` identifies the camera sample and the ray's place in its tree, for the light samples.
  Vec3f shadeSurface(const SurfaceHit& hit, const Material& material, const Vec3f& direction, int depth,
                     uint32_t sampleKey, TraceContext& context, size_t& shadowRays) const {
    Vec3f radiance = shadePhong(hit, material, -direction, sampleKey, context, shadowRays);
    if (depth >= scene_.render.maxDepth || !material.secondaryRays()) return radiance;
    const Vec3f& n = hit.shadingNormal;  // facing the incoming ray
    const float cosIncident = std::fmin(1.0f, std::fmax(0.0f, -dot(direction, n)));
    Vec3f reflected = material.reflectivity, transmitted(0.0f);
    Vec3f refractedDirection;
    if (material.transparency.x > 0 || material.transparency.y > 0 || material.transparency.z > 0) {
      // Snell: η = n_from / n_to; entering the object on its front face.
      const float eta = hit.frontFace ? 1.0f / material.ior : material.ior;
      const float sin2Transmitted = eta * eta * (1.0f - cosIncident * cosIncident);
      float fresnel = 1.0f;  // total internal reflection
      if (sin2Transmitted < 1.0f) {
        const float cosTransmitted = std::sqrt(1.0f - sin2Transmitted);
        refractedDirection = normalize(eta * direction + (eta * cosIncident - cosTransmitted) * n);
        fresnel = schlickFresnel(material.ior, eta <= 1.0f ? cosIncident : cosTransmitted);
      }
      reflected += material.transparency * fresnel;
      transmitted = material.transparency * (1.0f - fresnel);
    }
    const float opacity = material.opacity;
    radiance = radiance * opacity;
    Material scratch;
    auto trace = [&](const Vec3f& origin, const Vec3f& d, uint32_t branch) -> Vec3f {
      RTCRayHit rh = makeRay(origin, d, std::numeric_limits<float>::infinity(), context.time);
      rtcIntersect1(embree_.handle(), &context.rtc, &rh);
      if (Vec3f emitted; seesAreaLight(origin, d, rh, emitted)) return emitted;
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return scene_.background;
      SurfaceHit next = surfaceAt(embree_, rh, origin, d, context.time);
      const uint32_t key = uint32_t(detail::mixBits((uint64_t(sampleKey) << 2) | branch));
      return shadeSurface(next, materialAt(next, scratch), d, depth + 1, key, context, shadowRays);
    };
    if (reflected.x > 0 || reflected.y > 0 || reflected.z > 0) {
      const Vec3f r = normalize(direction + 2.0f * cosIncident * n);
      radiance += opacity * reflected * trace(offsetRayOrigin(hit.position, hit.geometricNormal), r, 1);
    }
    if (transmitted.x > 0 || transmitted.y > 0 || transmitted.z > 0)
      radiance += opacity * transmitted * trace(offsetRayOrigin(hit.position, -hit.geometricNormal), refractedDirection, 2);
    if (opacity < 1.0f)
      radiance += (1.0f - opacity) * trace(offsetRayOrigin(hit.position, -hit.geometricNormal), direction, 3);
    return radiance;
  }

  Vec3f shadePhong(const SurfaceHit& hit, const Material& material, const Vec3f& toViewer, uint32_t sampleKey,
                   TraceContext& context, size_t& shadowRays) const {
    Vec3f radiance = phongEmissionAmbient(material, scene_.ambient);
    const Vec3f shadowOrigin = offsetRayOrigin(hit.position, hit.geometricNormal);
    auto lit = [&](const LightSample& ls, bool onGeometry = false) {
      const Vec3f direct = phongDirect(material, hit.shadingNormal, ls.toLight, toViewer, ls.intensity);
      if (!(direct.x > 0 || direct.y > 0 || direct.z > 0)) return Vec3f(0.0f);
      if (onGeometry) {
        // The sampled point lies on a surface of the scene: aim from the offset origin at it and
        // stop short by more than the offsets and the intersection's rounding.
        const Vec3f toPoint = hit.position + ls.toLight * ls.distance - shadowOrigin;
        const float distance = length(toPoint);
        if (!(distance > 0)) return Vec3f(0.0f);
        return direct * lightTransmittance(shadowOrigin, toPoint / distance, distance * (1.0f - 1e-4f), context, shadowRays);
      }
      // Stop just short of the light so a light placed on a surface is not shadowed by it.
      const float distance = std::isinf(ls.distance) ? ls.distance : ls.distance * (1.0f - 1e-5f);
      return direct * lightTransmittance(shadowOrigin, ls.toLight, distance, context, shadowRays);
    };
    for (size_t l = 0; l < state_.lights.size(); ++l) {
      const Light& light = state_.lights[l];
      if (!light.isArea()) {
        radiance += lit(sampleLight(light, hit.position));
        continue;
      }
      // Stratified over the light: one pattern per (camera sample, ray, light).
      const uint32_t pattern = uint32_t(detail::mixBits((uint64_t(sampleKey) << 16) ^ l));
      Vec3f sum(0.0f);
      for (uint32_t k = 0; k < lightGrid_.count; ++k) {
        const Vec2f u = detail::cmjSample(k, lightGrid_, pattern);
        sum += light.type == LightType::Object ? lit(objectLights_[l]->sample(hit.position, u.x, u.y), true)
                                                : lit(sampleAreaLight(light, hit.position, u.x, u.y));
      }
      radiance += sum * (1.0f / float(lightGrid_.count));
    }
    return radiance;
  }

  // Whether the ray (traced into `rh`) sees an area light before the surface it hit, and that
  // light's radiance L_e in `emitted`.
  bool seesAreaLight(const Vec3f& origin, const Vec3f& direction, const RTCRayHit& rh, Vec3f& emitted) const {
    if (!anyAreaLight_) return false;
    float nearest = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? std::numeric_limits<float>::infinity() : rh.ray.tfar;
    const Light* seen = nullptr;
    for (const Light& light : state_.lights) {
      const float t = areaLightDistance(light, origin, direction, nearest);
      if (t < nearest) nearest = t, seen = &light;
    }
    if (seen) emitted = seen->intensity;
    return seen != nullptr;
  }

  // The fraction of light that reaches `origin` from `distance` along the unit `direction`: 0 or 1
  // past opaque surfaces; through transmitting ones, the product over the surfaces crossed of
  // (1 − opacity) + opacity·transparency — attenuated, not refracted (Whitted's shadow rays).
  Vec3f lightTransmittance(Vec3f origin, const Vec3f& direction, float distance, TraceContext& context,
                           size_t& shadowRays) const {
    if (!anyTransmits_) {
      RTCRay shadow = makeRay(origin, direction, distance, context.time).ray;
      rtcOccluded1(embree_.handle(), &context.rtc, &shadow);
      ++shadowRays;
      return Vec3f(shadow.tfar >= 0.0f ? 1.0f : 0.0f);  // Embree sets tfar to -inf when occluded
    }
    Vec3f transmittance(1.0f);
    for (int crossing = 0; crossing < kMaxShadowCrossings; ++crossing) {
      RTCRayHit rh = makeRay(origin, direction, distance, context.time);
      rtcIntersect1(embree_.handle(), &context.rtc, &rh);
      ++shadowRays;
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return transmittance;
      const SurfaceHit hit = surfaceAt(embree_, rh, origin, direction, context.time);
      const Material& m = state_.materials[size_t(hit.material)];
      if (!m.transmits()) return Vec3f(0.0f);
      transmittance = transmittance * (Vec3f(1.0f - m.opacity) + m.opacity * m.transparency);
      if (!(transmittance.x > 0 || transmittance.y > 0 || transmittance.z > 0)) return Vec3f(0.0f);
      if (!std::isinf(distance)) distance -= length(hit.position - origin);
      if (!(distance > 0)) return transmittance;
      origin = offsetRayOrigin(hit.position, -hit.geometricNormal);
    }
    return Vec3f(0.0f);
  }

  const Scene& scene_;
  const FrameState& state_;  // the camera, lights and materials at the frame's time
  const detail::EmbreeScene& embree_;
  const ChannelLayout& layout_;
  std::vector<ObjectAttributes> attributes_;
  Image& image_;
  PerspectiveCamera camera_;
  detail::SampleGrid grid_;
  detail::SampleGrid lightGrid_;
  std::atomic<size_t>& shadowRays_;
  const TextureSampler* textures_;
  bool anyTransmits_ = false;  // some material lets shadow rays through
  bool anyAreaLight_ = false;  // some light is a quad or a sphere, which rays can see
  std::vector<std::optional<detail::ObjectLight>> objectLights_;  // per light: the emitter of an "object" light
  uint64_t seed_ = 0;
  bool motionBlur_ = false, cameraMoves_ = false;
  double shutterOpenSeconds_ = 0, shutterSeconds_ = 0;
};

// The transforms per moving object at the time steps of a frame's shutter (its opening moment
// alone without motion blur); empty for still objects.
std::vector<std::vector<Transform>> placementsAt(const Scene& scene, double openSeconds, double shutterSeconds,
                                                  int timeSteps) {
  std::vector<std::vector<Transform>> steps(scene.objects.size());
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& object = scene.objects[i];
    if (!object.moves()) continue;
    for (int k = 0; k < timeSteps; ++k) {
      const double f = timeSteps > 1 ? double(k) / double(timeSteps - 1) : 0.0;
      steps[i].push_back(object.placement.at(openSeconds + f * shutterSeconds));
    }
  }
  return steps;
}

// Under motion blur, moving objects' transforms are sampled at this many moments of the shutter
// and interpolated linearly between them: enough to curve a streak along a turning motion.
constexpr int kMotionTimeSteps = 9;

}  // namespace

RenderMemory estimateRenderMemory(const Scene& scene) {
  RenderMemory m;
  size_t channels = 4;
  for (const std::string& aov : scene.render.aovs) channels += aovChannels(scene, aov).size();
  m.imageBytes = double(scene.render.width) * double(scene.render.height) * double(channels) * sizeof(float);
  // A generous figure for Embree's triangle BVH at medium quality (nodes and four-triangle leaves)
  // beside its copy of the vertices.
  for (const Object& o : scene.objects)
    m.accelerationBytes += 80.0 * double(o.mesh.triangleCount()) + 12.0 * double(o.mesh.positions.size()) +
                           40.0 * double(o.curveControls.size());
  return m;
}

namespace {

std::string gibibytes(double bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f GiB", bytes / double(1ull << 30));
  return text;
}

// The memory the system can give now (MemAvailable), or the physical memory where that is unknown.
double availableMemory() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  double kib;
  while (meminfo >> key >> kib) {
    if (key == "MemAvailable:") return kib * 1024.0;
    meminfo.ignore(256, '\n');
  }
  return double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGE_SIZE));
}

}  // namespace

void checkRenderMemory(const Scene& scene, double available) {
  const RenderMemory need = estimateRenderMemory(scene);
  if (!(available > 0) || need.total() <= 0.9 * available) return;
  size_t channels = 4;
  for (const std::string& aov : scene.render.aovs) channels += aovChannels(scene, aov).size();
  throw RuntimeError("the render would need about " + gibibytes(need.total()) + " (image " + gibibytes(need.imageBytes) +
                     ": " + std::to_string(scene.render.width) + "x" + std::to_string(scene.render.height) + " pixels x " +
                     std::to_string(channels) + " channels; acceleration structures " +
                     gibibytes(need.accelerationBytes) + "), but this machine has " + gibibytes(available) +
                     " available; lower render.width and height, the AOVs or the mesh detail");
}

struct Renderer::Impl {
  const Scene& scene;
  RenderOptions options;
  int threads;
  tbb::task_arena arena;
  std::unique_ptr<detail::EmbreeScene> embree;
  ChannelLayout layout;
  std::vector<std::string> channelNames;
  int timeSteps = 1;
  double buildSeconds = 0;

  Impl(const Scene& s, const RenderOptions& o)
      : scene(s),
        options(o),
        threads(o.threads > 0 ? o.threads : tbb::this_task_arena::max_concurrency()),
        arena(threads) {}
};

Renderer::Renderer(const Scene& scene, const RenderOptions& options) : impl_(std::make_unique<Impl>(scene, options)) {
  const RenderSettings& rs = scene.render;
  if (!scene.textures.empty() && !options.textures)
    throw RuntimeError("the scene has textures but the render was given no texture sampler");
  Impl& r = *impl_;
  r.channelNames = {"R", "G", "B", "A"};
  ChannelLayout& layout = r.layout;
  for (const std::string& aov : rs.aovs) {
    const int first = int(r.channelNames.size());
    if (aov == "Z") layout.z = first;
    else if (aov == "N") layout.normal = first;
    else if (aov == "albedo") layout.albedo = first;
    else if (aov == "objectId") layout.objectId = first;
    const std::vector<std::string> channels = aovChannels(scene, aov);
    if (channels.empty()) throw RuntimeError("unknown AOV \"" + aov + "\": neither built in nor a mesh attribute");
    if (layout.z != first && layout.normal != first && layout.albedo != first && layout.objectId != first)
      layout.attributes.push_back({aov, first, int(channels.size())});
    for (const std::string& c : channels) r.channelNames.push_back(c);
  }
  layout.count = int(r.channelNames.size());
  // The per-pixel accumulator of attribute channels is a fixed array.
  if (layout.count - 4 > 64) throw RuntimeError("too many AOV channels (" + std::to_string(layout.count - 4) + "); at most 64");
  checkRenderMemory(scene, availableMemory());
  r.timeSteps = rs.motionBlur() && scene.animated() ? kMotionTimeSteps : 1;
  using Clock = std::chrono::steady_clock;
  r.arena.execute([&] {
    const auto start = Clock::now();
    r.embree = std::make_unique<detail::EmbreeScene>(scene, r.threads, r.timeSteps);
    r.buildSeconds = std::chrono::duration<double>(Clock::now() - start).count();
  });
}

Renderer::~Renderer() = default;

Image Renderer::renderFrame(int frame) {
  Impl& r = *impl_;
  const Scene& scene = r.scene;
  const RenderSettings& rs = scene.render;
  Image image;
  image.width = rs.width;
  image.height = rs.height;
  image.channelNames = r.channelNames;
  image.pixels.assign(size_t(rs.width) * size_t(rs.height) * image.channelCount(), 0.0f);

  const double openSeconds = frameTime(rs, frame) + double(rs.shutterOpen) / rs.fps;
  const double shutterSeconds = double(rs.shutterClose - rs.shutterOpen) / rs.fps;
  const FrameState state = frameState(scene, openSeconds);
  using Clock = std::chrono::steady_clock;
  std::atomic<size_t> shadowRays{0};
  r.arena.execute([&] {
    const auto updateStart = Clock::now();
    r.embree->place(placementsAt(scene, openSeconds, shutterSeconds, r.timeSteps));
    const auto traceStart = Clock::now();
    const TileRenderer tiles(scene, state, frame, *r.embree, r.layout, image, shadowRays, r.options.textures);
    const int tilesX = (rs.width + kTileSize - 1) / kTileSize;
    const int tilesY = (rs.height + kTileSize - 1) / kTileSize;
    const size_t tileCount = size_t(tilesX) * size_t(tilesY);
    std::atomic<size_t> done{0};
    std::mutex progressMutex, nonFiniteMutex;
    TileRenderer::NonFinite nonFinite;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tileCount, 1), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t t = range.begin(); t != range.end(); ++t) {
        if (r.options.cancel && r.options.cancel->load()) return;  // the tiles left are skipped
        const int tx = int(t % size_t(tilesX)), ty = int(t / size_t(tilesX));
        tiles.renderTile(tx * kTileSize, ty * kTileSize, std::min(rs.width, (tx + 1) * kTileSize),
                         std::min(rs.height, (ty + 1) * kTileSize), nonFinite, nonFiniteMutex);
        const size_t finished = ++done;
        if (r.options.progress) {
          std::lock_guard<std::mutex> lock(progressMutex);
          r.options.progress(finished, tileCount);
        }
      }
    });
    if (r.options.cancel && r.options.cancel->load()) throw RenderCancelled();
    if (r.options.stats) {
      r.options.stats->nonFiniteSamples = nonFinite.samples;
      r.options.stats->nonFiniteX = nonFinite.x;
      r.options.stats->nonFiniteY = nonFinite.y;
      r.options.stats->buildSeconds = r.buildSeconds;
      r.options.stats->updateSeconds = std::chrono::duration<double>(traceStart - updateStart).count();
      r.options.stats->traceSeconds = std::chrono::duration<double>(Clock::now() - traceStart).count();
      r.options.stats->cameraRays = size_t(rs.width) * size_t(rs.height) * size_t(rs.spp);
      r.options.stats->shadowRays = shadowRays.load();
    }
  });
  return image;
}

Image render(const Scene& scene, const RenderOptions& options) {
  return Renderer(scene, options).renderFrame(scene.render.frames.start);
}

}  // namespace geri
