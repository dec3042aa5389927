// A scene texture as the scene names it and the texture sampler reads it: shared by the scene
// loader (which fills Scene::textures), the image reader that prepares them and the renderer.
#pragma once

#include "geri/core/vec.h"

#include <string>
#include <utility>

namespace geri {

// An image mapped onto surfaces by their UVs. Colour textures are decoded from sRGB to linear
// (unless the file holds floats, which are linear already); data textures are read as they are.
enum class TextureWrap { Repeat, Clamp, Mirror };

// An affine map of the surface's UVs before the lookup, in geri's UV convention (u across the
// image, v up it): uv' = offset + R(rotation)·(scale ⊙ uv), R turning counter-clockwise in the
// (u, v) plane. The default is the identity, with which the lookup is the plain one.
struct UvTransform {
  Vec2f offset{0, 0};
  float rotation = 0;  // radians
  Vec2f scale{1, 1};
  bool identity() const { return offset.x == 0 && offset.y == 0 && rotation == 0 && scale.x == 1 && scale.y == 1; }
  bool operator==(const UvTransform& o) const {
    return offset.x == o.offset.x && offset.y == o.offset.y && rotation == o.rotation && scale.x == o.scale.x &&
           scale.y == o.scale.y;
  }
};

struct Texture {
  Texture() = default;
  // Both axes wrapped by `wrap`, as most textures are.
  Texture(std::string path_, bool colour_ = true, TextureWrap wrap = TextureWrap::Repeat)
      : path(std::move(path_)), colour(colour_), wrapU(wrap), wrapV(wrap) {}

  std::string path;  // resolved
  bool colour = true;
  // How the texture continues outside 0..1 along u (across the image) and v (up it).
  TextureWrap wrapU = TextureWrap::Repeat, wrapV = TextureWrap::Repeat;
  UvTransform uvTransform;
  bool operator==(const Texture& o) const {
    return path == o.path && colour == o.colour && wrapU == o.wrapU && wrapV == o.wrapV && uvTransform == o.uvTransform;
  }
};

}  // namespace geri
