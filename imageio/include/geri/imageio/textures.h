// The scene's textures through OpenImageIO's TextureSystem: MIP-mapped, filtered lookups.
#pragma once

#include "geri/core/texture.h"
#include "geri/core/texture_sampler.h"

#include <memory>
#include <string>
#include <vector>

namespace geri {

// Prepares every texture (a scene's Scene::textures) before rendering: each image is converted once into a tiled,
// MIP-mapped OpenEXR in `cacheFolder` (colour textures decoded from sRGB to linear unless stored
// as floats), named by a hash of its path, size, modification time and decoding, and reused
// while the source is unchanged. An empty `cacheFolder` means $XDG_CACHE_HOME/geri/textures
// (~/.cache/geri/textures), or a folder under the system's temporary folder if that cannot be
// made. Throws InputError naming the file when an image cannot be read, RuntimeError when the
// cache cannot be written.
class ImageTextures final : public TextureSampler {
 public:
  explicit ImageTextures(const std::vector<Texture>& textures, const std::string& cacheFolder = "");
  ~ImageTextures() override;
  Vec3f sample(int index, float s, float t, float dsdx, float dtdx, float dsdy, float dtdy) const override;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace geri
