#include "geri/imageio/textures.h"

#include "oiio_module.h"

namespace geri {

// OpenImageIO's TextureSystem, in the OpenImageIO module (loaded here when it is not yet).
struct ImageTextures::State {
  std::unique_ptr<TextureSampler> sampler;
};

ImageTextures::ImageTextures(const std::vector<Texture>& textures, const std::string& cacheFolder)
    : state_(std::make_unique<State>()) {
  state_->sampler = detail::oiioModule().imageTextures(textures, cacheFolder);
}

ImageTextures::~ImageTextures() = default;

Vec3f ImageTextures::sample(int index, float s, float t, float dsdx, float dtdx, float dsdy, float dtdy) const {
  return state_->sampler->sample(index, s, t, dsdx, dtdx, dsdy, dtdy);
}

}  // namespace geri
