// Private to the renderer: the film. Its channel layout (R G B A, then each requested AOV's
// channels), the pixel filter that places the camera samples, and the accumulation of a pixel's
// samples into its channels. A new built-in AOV is declared in core/builtin_aovs.h, placed in
// channelLayout(), gathered in PixelSamples::addSurface() and written in PixelSamples::write()
// (the Cryptomatte AOVs in cryptomatte_film.h).
#pragma once

#include "surface_hit.h"
#include "geri/core/vec.h"
#include "geri/scene/scene.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace geri::detail {

// Maps u in [0, 1) to an offset from the pixel centre, distributed as the filter
// (filter importance sampling: every sample then carries weight one).
float filterOffset(PixelFilter filter, float u);

// The channel layout of the output image, as offsets into one pixel.
struct ChannelLayout {
  int z = -1, normal = -1, albedo = -1, objectId = -1;
  int cryptomatteObject = -1, cryptomatteMaterial = -1;  // each's first channel ({layer}00.R)
  int cryptomatteLevels = 0;                             // ranks of each Cryptomatte
  struct Attribute {
    std::string name;
    int offset, components;
  };
  std::vector<Attribute> attributes;  // AOVs of mesh attributes, in request order
  std::vector<std::string> names;     // every channel's name: R G B A, then the AOVs'
  int count = 4;
};

// The layout of scene.render.aovs. Throws RuntimeError for an AOV that is neither built in nor a
// mesh attribute, and for more than kMaxAovChannels AOV channels.
ChannelLayout channelLayout(const Scene& scene);

// The per-pixel accumulator of attribute channels is a fixed array.
constexpr int kMaxAovChannels = 64;

// Per object, the mesh attributes of the layout's attribute AOVs, in its order (null where the
// object has none, which reads as 0).
using AttributeSources = std::vector<const VertexAttribute*>;
std::vector<AttributeSources> attributeSources(const Scene& scene, const ChannelLayout& layout);

// One pixel's camera samples, summed per channel, then averaged into the image.
class PixelSamples {
 public:
  // Only the layout's attribute channels are cleared: the film has one of these per pixel.
  explicit PixelSamples(const ChannelLayout& layout) {
    for (int c = 0; c < layout.count - 4; ++c) attributeSums_[c] = 0.0f;
  }

  // A sample that saw the background, which covers nothing.
  void addBackground(const Vec3f& background) { colour_ += background; }
  // A sample that saw an area light: its radiance, covering the pixel; the other channels see
  // past it.
  void addLight(const Vec3f& emitted) {
    colour_ += emitted;
    coverage_ += 1.0f;
  }
  // A sample that saw a surface: its radiance (left out of the colour, and counted, when not
  // finite), the hit (shading normal as shaded), its albedo (the diffuse term shaded with), the
  // hit's camera depth and the sample's squared distance from the pixel centre (the nearest
  // sample to the centre names the pixel's object).
  void addSurface(const Vec3f& radiance, const SurfaceHit& hit, const Vec3f& albedo, float depth,
                  float centreDistance, const AttributeSources& sources, const ChannelLayout& layout) {
    if (std::isfinite(radiance.x) && std::isfinite(radiance.y) && std::isfinite(radiance.z)) colour_ += radiance;
    else ++nonFinite_;
    coverage_ += 1.0f;
    normalSum_ += hit.shadingNormal;
    albedoSum_ += albedo;
    for (size_t i = 0; i < layout.attributes.size(); ++i) {
      const VertexAttribute* a = sources[i];
      if (!a || !hit.triangle) continue;
      const auto& channel = layout.attributes[i];
      float* sums = &attributeSums_[channel.offset - 4];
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
    if (depth < nearestDepth_) nearestDepth_ = depth;  // std::fmin's result (a NaN depth is passed over), without its libm call
    if (centreDistance < objectIdDistance_) {
      objectIdDistance_ = centreDistance;
      objectId_ = float(hit.objectIndex + 1);
    }
  }

  // Samples whose radiance was NaN or infinite.
  size_t nonFinite() const { return nonFinite_; }

  // The pixel's channels, averaged over its `sampleCount` samples (the colour over its finite
  // ones), into `out` (layout.count values).
  void write(const ChannelLayout& layout, uint32_t sampleCount, float* out) const;

 private:
  Vec3f colour_{0.0f}, normalSum_{0.0f}, albedoSum_{0.0f};
  float coverage_ = 0.0f;
  float nearestDepth_ = std::numeric_limits<float>::infinity();
  float objectId_ = 0.0f, objectIdDistance_ = std::numeric_limits<float>::infinity();
  size_t nonFinite_ = 0;
  float attributeSums_[kMaxAovChannels];  // the attribute AOVs' channels (the layout's first count − 4)
};

// Inline: once per pixel, and at one sample per pixel as costly as the sample's own bookkeeping.
inline void PixelSamples::write(const ChannelLayout& layout, uint32_t sampleCount, float* out) const {
  const float inv = 1.0f / float(sampleCount);
  const float colourInv = nonFinite_ == 0 ? inv : nonFinite_ < sampleCount ? 1.0f / float(sampleCount - nonFinite_) : 0.0f;
  out[0] = colour_.x * colourInv;
  out[1] = colour_.y * colourInv;
  out[2] = colour_.z * colourInv;
  out[3] = coverage_ * inv;
  if (layout.z >= 0) out[layout.z] = nearestDepth_;
  if (layout.normal >= 0) {
    out[layout.normal] = normalSum_.x * inv;
    out[layout.normal + 1] = normalSum_.y * inv;
    out[layout.normal + 2] = normalSum_.z * inv;
  }
  if (layout.albedo >= 0) {
    out[layout.albedo] = albedoSum_.x * inv;
    out[layout.albedo + 1] = albedoSum_.y * inv;
    out[layout.albedo + 2] = albedoSum_.z * inv;
  }
  if (layout.objectId >= 0) out[layout.objectId] = objectId_;
  for (const auto& channel : layout.attributes) {
    for (int c = 0; c < channel.components; ++c) out[channel.offset + c] = attributeSums_[channel.offset - 4 + c] * inv;
  }
}

}  // namespace geri::detail
