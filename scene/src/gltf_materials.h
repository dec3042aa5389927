// Private to the glTF import: metallic-roughness materials as geri's Phong terms, their
// textures, and the images behind them (files next to the glTF file, or embedded bytes written
// to a cache folder, since geri reads textures by path). docs/gltf.md has the mapping.
#pragma once

#include "gltf_file.h"

#include <map>
#include <string>
#include <vector>

namespace tinygltf {
struct Image;
struct Material;
class Value;
}

namespace geri::detail {

// tinygltf's image callback (its LoadImageDataFunction), with the model being loaded as its
// user data: embedded images keep their encoded bytes, external ones only their URI; nothing is
// decoded. It checks what tinygltf does not: that an embedded image's buffer view lies inside
// its buffer (found by tests/fuzz/fuzz_gltf).
bool keepEncodedGltfImage(tinygltf::Image* image, int imageIndex, std::string* error, std::string* warning,
                          int requestedWidth, int requestedHeight, const unsigned char* bytes, int size,
                          void* modelBeingLoaded);

class GltfMaterials {
 public:
  explicit GltfMaterials(GltfFile& file) : file_(file) {}

  // The scene material for glTF material `gltfMaterial` (−1: none, the default grey), added to
  // file.scene with its textures on first use. `user` names the primitive, for messages.
  int materialIndex(int gltfMaterial, const std::string& user);
  // The TEXCOORD_n set the textures of glTF material `gltfMaterial` (−1: none) read: theirs
  // when they agree (the KHR_texture_transform texCoord overriding a reference's own), else 0
  // with a note in the file's ignored features. Geri carries one UV set per mesh.
  int texcoordSet(int gltfMaterial);

 private:
  using Extensions = std::map<std::string, tinygltf::Value>;  // tinygltf::ExtensionMap

  Material phongMaterial(size_t m);
  float emissiveStrength(const tinygltf::Material& source, const std::string& name) const;
  void mapTransmission(const tinygltf::Material& source, const std::string& name, Material& material) const;
  float indexOfRefraction(const tinygltf::Material& source, const std::string& name) const;
  int textureIndex(int gltfTexture, int texCoord, const Extensions& extensions, bool colour, const std::string& user);
  int referencedSet(int texCoord, const Extensions& extensions, const std::string& user) const;
  void noteIgnoredExtensions(const Extensions& extensions, const std::vector<std::string>& implemented);
  std::string imagePath(size_t image);
  std::string materialPrefix() const;

  GltfFile& file_;
  std::map<int, int> materials_;  // glTF material (−1: none) → scene material
  std::map<int, int> texcoordSets_;  // glTF material → its TEXCOORD set
  std::map<size_t, std::string> imagePaths_;
};

}  // namespace geri::detail
