// Private to the renderer: one frame's pixels. Per pixel, its camera samples (film position by
// the pixel filter, lens point, moment in the shutter, all keyed by (seed, pixel, sample)), each
// traced by the integrator and summed by the film. Built once per frame from the frame's lights,
// materials and camera; renderTile() is called from the render loop's threads.
#pragma once

#include "cryptomatte_film.h"
#include "embree_scene.h"
#include "film.h"
#include "light_visibility.h"
#include "materials.h"
#include "sampling.h"
#include "scene_lights.h"
#include "whitted_integrator.h"
#include "geri/core/image.h"
#include "geri/core/texture_sampler.h"
#include "geri/renderer/camera.h"
#include "geri/scene/frame.h"
#include "geri/scene/scene.h"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

namespace geri::detail {

class TileRenderer {
 public:
  TileRenderer(const Scene& scene, const FrameState& state, int frame, const EmbreeScene& embree,
               const ChannelLayout& layout, Image& image, std::atomic<size_t>& shadowRays,
               const TextureSampler* textures);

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

  // Renders the pixels [x0, x1) × [y0, y1) into the image.
  void renderTile(int x0, int y0, int x1, int y1, NonFinite& nonFinite, std::mutex& nonFiniteMutex) const;

 private:
  // Camera rays are traced in packets of this many (Embree's 8-wide packets are native on AVX2
  // and AVX-512 builds; 16-wide ones are emulated in Debian's).
  static constexpr uint32_t kCameraPacket = 8;
  static constexpr bool kCameraPackets = false;  // see renderPixels

  // Renders the `pixels` (1 to kCameraPacket) pixels from (x0, y) rightwards into the image, and
  // counts in `nonFinite` their samples that were not finite. `visible`: the tile's scratch for
  // the surface a sample sees; `mattes`: its Cryptomatte accumulators, one per pixel, with
  // kMattes (a template parameter, so that a render without Cryptomatte AOVs runs the per-sample
  // loop it ran before they existed).
  template <bool kMattes>
  void renderPixels(int x0, int y, int pixels, size_t& shadowRays, VisibleSurface& visible,
                    CryptomatteFilm::Pixel* mattes, NonFinite& nonFinite) const;

  const Scene& scene_;
  const ChannelLayout& layout_;
  std::vector<AttributeSources> attributes_;  // per object
  CryptomatteFilm cryptomatte_;
  Image& image_;
  const EmbreeScene& embree_;  // camera rays are traced here, in packets
  PerspectiveCamera camera_;
  SampleGrid grid_;
  std::atomic<size_t>& shadowRays_;
  SceneLights lights_;
  LightVisibility visibility_;
  SurfaceMaterials materials_;
  WhittedIntegrator integrator_;
  uint64_t seed_ = 0;
  bool motionBlur_ = false, cameraMoves_ = false;
  double shutterOpenSeconds_ = 0, shutterSeconds_ = 0;
};

}  // namespace geri::detail
