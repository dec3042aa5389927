// What the renderer asks of textures: a filtered colour lookup over a footprint. The renderer
// itself reads no image files; imageio/textures.h implements this with OpenImageIO, and the
// renderer sees only this interface.
#pragma once

#include "geri/core/vec.h"

namespace geri {

class TextureSampler {
 public:
  virtual ~TextureSampler() = default;
  // The linear RGB of scene texture `index` at texture coordinates (s, t) — s across, t down the
  // image, both 0..1 over it — averaged over the parallelogram footprint spanned by (dsdx, dtdx)
  // and (dsdy, dtdy), one pixel's step in x and in y. Thread-safe.
  virtual Vec3f sample(int index, float s, float t, float dsdx, float dtdx, float dsdy, float dtdy) const = 0;
};

}  // namespace geri
