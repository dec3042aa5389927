// A scene texture as the scene names it and the texture sampler reads it: shared by the scene
// loader (which fills Scene::textures), the image reader that prepares them and the renderer.
#pragma once

#include <string>

namespace geri {

// An image mapped onto surfaces by their UVs. Colour textures are decoded from sRGB to linear
// (unless the file holds floats, which are linear already); data textures are read as they are.
enum class TextureWrap { Repeat, Clamp, Mirror };
struct Texture {
  std::string path;  // resolved
  bool colour = true;
  TextureWrap wrap = TextureWrap::Repeat;
};

}  // namespace geri
