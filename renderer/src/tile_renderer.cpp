#include "tile_renderer.h"

#include <algorithm>
#include <limits>
#include <optional>

namespace geri::detail {

namespace {

// The key of a pixel's lens-sample pattern, from that of its film samples.
inline uint32_t lensPattern(uint32_t pattern) { return pattern * 0x9e3779b9u + 0x7f4a7c15u; }
// ... and of its time samples under motion blur.
inline uint32_t timePattern(uint32_t pattern) { return pattern * 0x85ebca6bu + 0x165667b1u; }

// Lane i of an 8-ray packet set to, or read as, one ray and its hit.
inline void setLane(RTCRayHit8& p, uint32_t i, const RTCRayHit& r) {
  p.ray.org_x[i] = r.ray.org_x, p.ray.org_y[i] = r.ray.org_y, p.ray.org_z[i] = r.ray.org_z;
  p.ray.dir_x[i] = r.ray.dir_x, p.ray.dir_y[i] = r.ray.dir_y, p.ray.dir_z[i] = r.ray.dir_z;
  p.ray.tnear[i] = r.ray.tnear, p.ray.tfar[i] = r.ray.tfar, p.ray.time[i] = r.ray.time;
  p.ray.mask[i] = r.ray.mask, p.ray.id[i] = r.ray.id, p.ray.flags[i] = r.ray.flags;
  p.hit.geomID[i] = r.hit.geomID, p.hit.instID[0][i] = r.hit.instID[0];
}
inline RTCRayHit laneOf(const RTCRayHit8& p, uint32_t i) {
  RTCRayHit r;
  r.ray.org_x = p.ray.org_x[i], r.ray.org_y = p.ray.org_y[i], r.ray.org_z = p.ray.org_z[i];
  r.ray.dir_x = p.ray.dir_x[i], r.ray.dir_y = p.ray.dir_y[i], r.ray.dir_z = p.ray.dir_z[i];
  r.ray.tnear = p.ray.tnear[i], r.ray.tfar = p.ray.tfar[i], r.ray.time = p.ray.time[i];
  r.ray.mask = p.ray.mask[i], r.ray.id = p.ray.id[i], r.ray.flags = p.ray.flags[i];
  r.hit.Ng_x = p.hit.Ng_x[i], r.hit.Ng_y = p.hit.Ng_y[i], r.hit.Ng_z = p.hit.Ng_z[i];
  r.hit.u = p.hit.u[i], r.hit.v = p.hit.v[i];
  r.hit.primID = p.hit.primID[i], r.hit.geomID = p.hit.geomID[i], r.hit.instID[0] = p.hit.instID[0][i];
  return r;
}

}  // namespace

TileRenderer::TileRenderer(const Scene& scene, const FrameState& state, int frame, const EmbreeScene& embree,
                           const ChannelLayout& layout, Image& image, std::atomic<size_t>& shadowRays,
                           const TextureSampler* textures)
    : scene_(scene),
      layout_(layout),
      attributes_(attributeSources(scene, layout)),
      cryptomatte_(scene, layout),
      image_(image),
      embree_(embree),
      camera_(state.camera, scene.render.width, scene.render.height),
      grid_(uint32_t(scene.render.spp)),
      shadowRays_(shadowRays),
      lights_(scene, state),
      visibility_(embree, state.materials),
      materials_(scene, state.materials, camera_, textures),
      integrator_(scene, state, embree, lights_, visibility_, materials_) {
  // Each frame its own noise (frame 0 keeps the scene's seed), the same however it is reached.
  seed_ = scene.render.seed + uint64_t(frame) * 0x9e3779b97f4a7c15ull;
  const RenderSettings& rs = scene.render;
  motionBlur_ = rs.motionBlur() && scene.animated();
  cameraMoves_ = motionBlur_ && scene.cameraMotion.animated();
  shutterOpenSeconds_ = frameTime(rs, frame) + double(rs.shutterOpen) / rs.fps;
  shutterSeconds_ = double(rs.shutterClose - rs.shutterOpen) / rs.fps;
}

void TileRenderer::renderTile(int x0, int y0, int x1, int y1, NonFinite& nonFinite, std::mutex& nonFiniteMutex) const {
  size_t shadowRays = 0;
  NonFinite tile;
  VisibleSurface visible;  // once per tile: it holds a Material, whose construction is not free
  CryptomatteFilm::Pixel mattes[kCameraPacket];
  const bool withMattes = cryptomatte_.enabled();
  // With fewer samples than a packet holds, a packet takes the samples of a run of neighbouring
  // pixels in the row.
  const int run = int(std::max<uint32_t>(1, kCameraPacket / grid_.count));
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; x += run) {
      const int pixels = std::min(run, x1 - x);
      if (withMattes) renderPixels<true>(x, y, pixels, shadowRays, visible, mattes, tile);
      else renderPixels<false>(x, y, pixels, shadowRays, visible, mattes, tile);
    }
  shadowRays_ += shadowRays;  // once per tile: a shared counter per ray would cost more than the ray
  if (tile.samples) {
    std::lock_guard<std::mutex> lock(nonFiniteMutex);
    nonFinite.add(tile.x, tile.y, tile.samples);
  }
}

template <bool kMattes>
void TileRenderer::renderPixels(int x0, int y, int pixels, size_t& shadowRays, VisibleSurface& visible,
                                CryptomatteFilm::Pixel* mattes, NonFinite& nonFinite) const {
  const RenderSettings& rs = scene_.render;
  uint32_t patterns[kCameraPacket];
  std::optional<PixelSamples> film[kCameraPacket];
  for (int j = 0; j < pixels; ++j) {
    patterns[j] = pixelPatternKey(seed_, uint32_t(x0 + j), uint32_t(y));
    film[j].emplace(layout_);
    if constexpr (kMattes) cryptomatte_.clear(mattes[j]);
  }
  TraceContext context;
  rtcInitIntersectContext(&context.rtc);
  // A pixel's camera rays start at one point (or one lens) and part by less than a pixel, a run
  // of neighbours' by a few pixels: a packet of them is as coherent as rays get, which Embree is
  // told (the flag is worth ~1.5x over single rays on primary rays; bench_render measures it).
  // Secondary and shadow rays stay single.
  RTCIntersectContext coherent;
  rtcInitIntersectContext(&coherent);
  coherent.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;

  // One packet's camera samples: generated first, traced together, then shaded and added to the
  // film in sample order (so the sums, and the image, are those of one sample at a time).
  struct CameraSample {
    float dx, dy, time;
    Vec3f origin, direction;
    const PerspectiveCamera* camera;
  };
  CameraSample lane[kCameraPacket];
  const uint32_t total = uint32_t(pixels) * grid_.count;  // the run's samples, pixel by pixel
  std::optional<PerspectiveCamera> movingCamera[kCameraPacket];
  RTCRayHit8 packet;
  for (uint32_t first = 0; first < total; first += kCameraPacket) {
    const uint32_t n = std::min(kCameraPacket, total - first);
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t j = (first + i) / grid_.count, s = (first + i) % grid_.count;
      const uint32_t pattern = patterns[j];
      const int x = x0 + int(j);
      CameraSample& c = lane[i];
      const Vec2f u = cmjSample(s, grid_, pattern);
      c.dx = filterOffset(rs.filter, u.x), c.dy = filterOffset(rs.filter, u.y);
      // Under motion blur, the sample's moment in the shutter: stratified over the pixel's samples
      // (one axis of a third pattern), shared by every ray the sample spawns.
      c.time = 0;
      c.camera = &camera_;
      if (motionBlur_) {
        c.time = cmjSample(s, grid_, timePattern(pattern)).x;
        if (cameraMoves_) {
          movingCamera[i].emplace(cameraAt(scene_, shutterOpenSeconds_ + double(c.time) * shutterSeconds_),
                                  rs.width, rs.height);
          c.camera = &*movingCamera[i];
        }
      }
      if (c.camera->thinLens()) {
        // The lens point from a second stratified pattern of the same pixel, decorrelated from the
        // film positions by its own key, so both the film and the lens samples are stratified.
        const Vec2f lens = cmjSample(s, grid_, lensPattern(pattern));
        c.camera->generateRay(float(x) + 0.5f + c.dx, float(y) + 0.5f + c.dy, lens.x, lens.y, c.origin, c.direction);
      } else {
        c.camera->generateRay(float(x) + 0.5f + c.dx, float(y) + 0.5f + c.dy, c.origin, c.direction);
      }
    }

    // Under motion blur the rays go one at a time: Embree's packet traversal interpolates moving
    // geometry at each lane's time with other arithmetic than single rays, and hits would move by
    // an ulp against the renders made before packets (still scenes hit bit for bit the same).
    // Packets are switched off: under AddressSanitizer rtcIntersect8 faults inside Embree (a
    // read at a small wild address) on sphere and mesh scenes, which the release build does not
    // show; until that is understood every camera ray goes alone, as before packets.
    const bool singles = !kCameraPackets || n == 1 || motionBlur_;
    RTCRayHit single[kCameraPacket];
    if (singles) {
      for (uint32_t i = 0; i < n; ++i) {
        single[i] = makeRay(lane[i].origin, lane[i].direction, std::numeric_limits<float>::infinity(), lane[i].time);
        rtcIntersect1(embree_.handle(), &context.rtc, &single[i]);
      }
    } else {
      int valid[kCameraPacket];
      for (uint32_t i = 0; i < kCameraPacket; ++i) {
        const CameraSample& c = lane[i < n ? i : 0];  // idle lanes hold a copy, never traced
        valid[i] = i < n ? -1 : 0;
        setLane(packet, i, makeRay(c.origin, c.direction, std::numeric_limits<float>::infinity(), c.time));
      }
      rtcIntersect8(valid, embree_.handle(), &coherent, &packet);
    }

    for (uint32_t i = 0; i < n; ++i) {
      const CameraSample& c = lane[i];
      const uint32_t j = (first + i) / grid_.count, s = (first + i) % grid_.count;
      const uint32_t pattern = patterns[j];
      PixelSamples& samples = *film[j];
      const RTCRayHit rh = singles ? single[i] : laneOf(packet, i);
      context.time = c.time;
      const uint32_t sampleKey = uint32_t(mixBits((uint64_t(pattern) << 32) | s));
      Vec3f radiance;
      switch (integrator_.cameraHit(c.origin, c.direction, rh, sampleKey, context, shadowRays, radiance, visible)) {
        case RaySees::AreaLight:
          samples.addLight(radiance);
          break;
        case RaySees::Background:
          samples.addBackground(radiance);
          break;
        case RaySees::Surface:
          samples.addSurface(radiance, visible.hit, visible.terms->kd, c.camera->depth(visible.hit.position),
                             c.dx * c.dx + c.dy * c.dy, attributes_[size_t(visible.hit.objectIndex)], layout_);
          if constexpr (kMattes) cryptomatte_.addSurface(mattes[j], visible.hit.objectIndex, visible.hit.material);
          break;
      }
    }
  }

  for (int j = 0; j < pixels; ++j) {
    const int x = x0 + j;
    float* out = &image_.pixels[(size_t(y - image_.originY) * size_t(image_.width) + size_t(x - image_.originX)) *
                                size_t(layout_.count)];
    film[j]->write(layout_, grid_.count, out);
    if constexpr (kMattes) cryptomatte_.write(mattes[j], grid_.count, out);
    nonFinite.add(x, y, film[j]->nonFinite());
  }
}

}  // namespace geri::detail
