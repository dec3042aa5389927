// The render loop: the frame's tiles over TBB's threads in the renderer's own arena, progress
// and cancellation between tiles, and the timings. What a pixel is made of is tile_renderer.*.
#include "geri/renderer/render.h"

#include "embree_scene.h"
#include "feature_lines.h"
#include "film.h"
#include "render_memory.h"
#include "tile_renderer.h"
#include "geri/core/error.h"
#include "geri/scene/frame.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>

namespace geri {

namespace {

constexpr int kTileSize = 32;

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

struct Renderer::Impl {
  const Scene& scene;
  RenderOptions options;
  int threads;
  tbb::task_arena arena;
  std::unique_ptr<detail::EmbreeScene> embree;
  detail::ChannelLayout layout;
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
  r.layout = detail::channelLayout(scene);
  checkRenderMemory(scene, detail::availableMemory());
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
  // The crop window's pixels, each rendered as in the whole frame (its samples depend on its
  // place in the frame only), so that crops assemble into the frame bit for bit.
  const int px0 = rs.pixelX0(), py0 = rs.pixelY0(), px1 = rs.pixelX1(), py1 = rs.pixelY1();
  if (!(0 <= px0 && px0 < px1 && px1 <= rs.width && 0 <= py0 && py0 < py1 && py1 <= rs.height))
    throw RuntimeError("the crop window holds no pixel of the image");
  Image image;
  image.width = px1 - px0;
  image.height = py1 - py0;
  if (!rs.crop.whole()) {
    image.originX = px0;
    image.originY = py0;
    image.displayWidth = rs.width;
    image.displayHeight = rs.height;
  }
  image.channelNames = r.layout.names;
  image.pixels.assign(size_t(image.width) * size_t(image.height) * image.channelCount(), 0.0f);

  const double openSeconds = frameTime(rs, frame) + double(rs.shutterOpen) / rs.fps;
  const double shutterSeconds = double(rs.shutterClose - rs.shutterOpen) / rs.fps;
  const FrameState state = frameState(scene, openSeconds);
  using Clock = std::chrono::steady_clock;
  std::atomic<size_t> shadowRays{0};
  r.arena.execute([&] {
    const auto updateStart = Clock::now();
    r.embree->place(placementsAt(scene, openSeconds, shutterSeconds, r.timeSteps));
    const auto traceStart = Clock::now();
    const detail::TileRenderer tiles(scene, state, frame, *r.embree, r.layout, image, shadowRays, r.options.textures);
    const int tilesX = (image.width + kTileSize - 1) / kTileSize;
    const int tilesY = (image.height + kTileSize - 1) / kTileSize;
    const size_t tileCount = size_t(tilesX) * size_t(tilesY);
    std::atomic<size_t> done{0};
    std::mutex progressMutex, nonFiniteMutex;
    detail::TileRenderer::NonFinite nonFinite;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tileCount, 1), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t t = range.begin(); t != range.end(); ++t) {
        if (r.options.cancel && r.options.cancel->load()) return;  // the tiles left are skipped
        const int tx = int(t % size_t(tilesX)), ty = int(t / size_t(tilesX));
        tiles.renderTile(px0 + tx * kTileSize, py0 + ty * kTileSize, std::min(px1, px0 + (tx + 1) * kTileSize),
                         std::min(py1, py0 + (ty + 1) * kTileSize), nonFinite, nonFiniteMutex);
        const size_t finished = ++done;
        if (r.options.progress) {
          std::lock_guard<std::mutex> lock(progressMutex);
          r.options.progress(finished, tileCount);
        }
      }
    });
    if (r.options.cancel && r.options.cancel->load()) throw RenderCancelled();
    if (std::any_of(scene.objects.begin(), scene.objects.end(), [](const Object& o) { return o.lines.any(); }))
      detail::drawFeatureLines(scene, state, openSeconds, shutterSeconds, *r.embree, image);
    if (r.options.stats) {
      r.options.stats->nonFiniteSamples = nonFinite.samples;
      r.options.stats->nonFiniteX = nonFinite.x;
      r.options.stats->nonFiniteY = nonFinite.y;
      r.options.stats->buildSeconds = r.buildSeconds;
      r.options.stats->updateSeconds = std::chrono::duration<double>(traceStart - updateStart).count();
      r.options.stats->traceSeconds = std::chrono::duration<double>(Clock::now() - traceStart).count();
      r.options.stats->cameraRays = size_t(image.width) * size_t(image.height) * size_t(rs.spp);
      r.options.stats->shadowRays = shadowRays.load();
    }
  });
  return image;
}

Image render(const Scene& scene, const RenderOptions& options) {
  return Renderer(scene, options).renderFrame(scene.render.frames.start);
}

}  // namespace geri
