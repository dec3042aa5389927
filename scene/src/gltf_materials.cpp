#include "gltf_materials.h"

#include "geri/core/error.h"

// Debian ships tinygltf as a shared library with the implementation compiled in.
#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>
#include <vector>

namespace geri::detail {

namespace {

namespace fs = std::filesystem;

// Percent-escapes in a URI (%20 for a space) back to the bytes they stand for.
std::string decodeUri(const std::string& uri) {
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      out += char(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

// FNV-1a, 64 bits (Fowler, Noll, Vo): names a cached image by its content.
uint64_t contentHash(const std::vector<unsigned char>& bytes) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  return h;
}

// Where embedded images are written for the renderer to read by path: $XDG_CACHE_HOME/geri/gltf,
// or ~/.cache/geri/gltf (the XDG base-directory default).
fs::path imageCacheDir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && *xdg && fs::path(xdg).is_absolute()) return fs::path(xdg) / "geri" / "gltf";
  const char* home = std::getenv("HOME");
  if (home && *home) return fs::path(home) / ".cache" / "geri" / "gltf";
  throw RuntimeError("cannot cache embedded glTF images: neither XDG_CACHE_HOME nor HOME is set");
}

bool sameFileContent(const fs::path& path, const std::vector<unsigned char>& bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  const std::vector<unsigned char> existing((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return existing == bytes;
}

// Writes the bytes to the cache once (a file of the same name and content is reused); the write
// goes through a temporary file so a concurrent reader never sees half an image.
std::string cacheImage(const std::vector<unsigned char>& bytes, const std::string& extension) {
  char name[32];
  std::snprintf(name, sizeof name, "%016llx", static_cast<unsigned long long>(contentHash(bytes)));
  const fs::path dir = imageCacheDir();
  const fs::path path = dir / (std::string(name) + "." + extension);
  if (sameFileContent(path, bytes)) return path.string();
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path temporary = dir / (std::string(name) + ".tmp" + std::to_string(::getpid()));
  {
    std::ofstream out(temporary, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out) throw RuntimeError("cannot write the embedded glTF image cache file " + temporary.string());
  }
  fs::rename(temporary, path, ec);
  if (ec) throw RuntimeError("cannot write the embedded glTF image cache file " + path.string() + ": " + ec.message());
  return path.string();
}

// The file extension for an encoded image, from its signature (the MIME type may be missing or
// wrong); empty for formats geri cannot read.
std::string imageExtension(const std::vector<unsigned char>& bytes) {
  static const unsigned char png[] = {0x89, 'P', 'N', 'G'};
  static const unsigned char jpeg[] = {0xFF, 0xD8, 0xFF};
  if (bytes.size() >= 4 && std::equal(png, png + 4, bytes.begin())) return "png";
  if (bytes.size() >= 3 && std::equal(jpeg, jpeg + 3, bytes.begin())) return "jpg";
  return "";
}

TextureWrap wrapMode(int glWrap) {
  switch (glWrap) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return TextureWrap::Clamp;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return TextureWrap::Mirror;
    default: return TextureWrap::Repeat;
  }
}

constexpr const char* kTextureTransform = "KHR_texture_transform";
constexpr const char* kTransmission = "KHR_materials_transmission";
constexpr const char* kIor = "KHR_materials_ior";

const tinygltf::Value* extensionValue(const tinygltf::ExtensionMap& extensions, const char* name) {
  const auto it = extensions.find(name);
  return it == extensions.end() ? nullptr : &it->second;
}

// `key` of an extension object as [a, b] of finite numbers; false when absent.
bool numberPair(const GltfFile& file, const tinygltf::Value& object, const char* key, const std::string& element,
                double pair[2]) {
  if (!object.Has(key)) return false;
  const tinygltf::Value& v = object.Get(key);
  bool ok = v.IsArray() && v.ArrayLen() == 2;
  for (int i = 0; ok && i < 2; ++i) {
    ok = v.Get(i).IsNumber() && std::isfinite(v.Get(i).GetNumberAsDouble());
    if (ok) pair[i] = v.Get(i).GetNumberAsDouble();
  }
  if (!ok) file.fail(element, std::string(key) + " is not [s, t] of two finite numbers");
  return true;
}

// KHR_texture_transform (its extension spec) maps glTF's texture coordinates p = (s, t), t down
// the image, to offset + R·(scale ⊙ p), with R the rotation by `rotation` radians that
// implementations and the sample model TextureTransformTest agree on: s' = cos·s + sin·t,
// t' = −sin·s + cos·t, counter-clockwise as the UV map is drawn with t down (the GLSL listing in
// the spec has it transposed: KhronosGroup/glTF issue 1563). Geri's UVs are (u, v) = F(s, t) =
// (s, 1 − t) and it samples at F(uv'), so its map is F∘A∘F. With D = diag(1, −1),
// D·R·D is the rotation by the same angle counter-clockwise in (u, v) (v up), the scales stay,
// and the offset becomes (offset_s + scale_t·sin r, 1 − offset_t − scale_t·cos r): zero for the
// default transform, which stays the identity.
UvTransform gltfUvTransform(const GltfFile& file, const tinygltf::Value& transform, const std::string& element) {
  if (!transform.IsObject()) file.fail(element, "is not an object");
  double offset[2] = {0, 0}, scale[2] = {1, 1}, rotation = 0;
  numberPair(file, transform, "offset", element, offset);
  numberPair(file, transform, "scale", element, scale);
  if (transform.Has("rotation")) {
    const tinygltf::Value& r = transform.Get("rotation");
    if (!r.IsNumber() || !std::isfinite(r.GetNumberAsDouble())) file.fail(element, "rotation is not a finite number");
    rotation = r.GetNumberAsDouble();
  }
  UvTransform t;
  if (offset[0] == 0 && offset[1] == 0 && scale[0] == 1 && scale[1] == 1 && rotation == 0) return t;
  t.rotation = float(rotation);
  t.scale = Vec2f(float(scale[0]), float(scale[1]));
  t.offset = Vec2f(float(offset[0] + scale[1] * std::sin(rotation)),
                   float(1.0 - offset[1] - scale[1] * std::cos(rotation)));
  for (float v : {t.offset.x, t.offset.y, t.rotation, t.scale.x, t.scale.y})
    if (!std::isfinite(v)) file.fail(element, "offset, rotation or scale is too large for single precision");
  return t;
}

}  // namespace

bool keepEncodedGltfImage(tinygltf::Image* image, int imageIndex, std::string* error, std::string*, int, int,
                          const unsigned char* bytes, int size, void* modelBeingLoaded) {
  const auto& model = *static_cast<const tinygltf::Model*>(modelBeingLoaded);
  if (image->uri.empty() && image->bufferView >= 0) {
    // tinygltf has checked that the view and its buffer exist.
    const tinygltf::BufferView& view = model.bufferViews[size_t(image->bufferView)];
    const size_t bufferBytes = model.buffers[size_t(view.buffer)].data.size();
    if (view.byteOffset > bufferBytes || view.byteLength > bufferBytes - view.byteOffset) {
      if (error)
        *error += "images[" + std::to_string(imageIndex) + "]: buffer view " + std::to_string(image->bufferView) +
                  " (bytes " + std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
                  ") is out of range of buffer " + std::to_string(view.buffer) + " (" + std::to_string(bufferBytes) +
                  " bytes); expected the image's bytes inside the buffer";
      return false;
    }
  }
  if (image->uri.empty() && bytes && size > 0) image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

std::string GltfMaterials::materialPrefix() const { return fs::path(file_.include.path).stem().string() + "/"; }

int GltfMaterials::materialIndex(int gltfMaterial, const std::string& user) {
  if (gltfMaterial != -1) file_.checkIndex(gltfMaterial, file_.model.materials.size(), user, "material");
  if (auto it = materials_.find(gltfMaterial); it != materials_.end()) return it->second;
  Material material;
  if (gltfMaterial == -1) {
    // The spec's default material is white and fully rough; a mid grey reads better under
    // Phong and is what the scene format uses for meshes without materials.
    material.name = materialPrefix() + "default";
    material.kd = material.ka = Vec3f(0.8f);
    material.ks = Vec3f(0.0f);
  } else {
    material = phongMaterial(size_t(gltfMaterial));
  }
  file_.scene.materials.push_back(material);
  return materials_[gltfMaterial] = int(file_.scene.materials.size() - 1);
}

// Metallic-roughness to Phong (docs/gltf.md): metals reflect their base colour specularly and
// have no diffuse part, dielectrics a 4 % white highlight; the highlight's width follows the
// GGX roughness α = roughness² through the Blinn-Phong exponent 2/α² − 2 (Walter et al. 2007,
// "Microfacet models for refraction through rough surfaces").
Material GltfMaterials::phongMaterial(size_t m) {
  const tinygltf::Material& source = file_.model.materials[m];
  const std::string name = gltfIndexed("materials", m);
  const auto& pbr = source.pbrMetallicRoughness;
  file_.requireNumbers(pbr.baseColorFactor, 4, name, "pbrMetallicRoughness.baseColorFactor");
  if (!std::isfinite(pbr.metallicFactor) || !std::isfinite(pbr.roughnessFactor))
    file_.fail(name, "metallicFactor or roughnessFactor is not finite");
  Material material;
  material.name = materialPrefix() + (source.name.empty() ? name : source.name);
  const Vec3f base = gltfVec3(pbr.baseColorFactor);
  const float metallic = std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f);
  const float roughness = std::clamp(float(pbr.roughnessFactor), 0.0f, 1.0f);
  material.kd = material.ka = base * (1.0f - metallic);
  material.ks = Vec3f(0.04f) * (1.0f - metallic) + base * metallic;
  const double alpha = double(roughness) * roughness;
  material.shininess = alpha > 0 ? float(std::clamp(2.0 / (alpha * alpha) - 2.0, 1.0, 10000.0)) : 10000.0f;
  // Phong alone leaves a metal black but for its highlight: smooth metals also mirror their
  // surroundings by a Whitted reflection, fading out as they roughen.
  material.reflectivity = base * (metallic * (1.0f - roughness) * (1.0f - roughness));
  if (!source.emissiveFactor.empty()) {
    file_.requireNumbers(source.emissiveFactor, 3, name, "emissiveFactor");
    material.emission = gltfVec3(source.emissiveFactor) * emissiveStrength(source, name);
  }
  if (source.alphaMode == "BLEND") material.opacity = std::clamp(float(pbr.baseColorFactor[3]), 0.0f, 1.0f);
  else if (source.alphaMode == "MASK") file_.ignored.add("alphaMode MASK", "material");
  if (extensionValue(source.extensions, kIor)) {
    // KHR_materials_ior: the dielectric's reflectance at normal incidence F0 = ((ior − 1)/(ior + 1))²
    // (0.04 at the core spec's 1.5) in the highlight, and geri's ior for refraction.
    const float ior = indexOfRefraction(source, name);
    const double f0 = ior == 0 ? 1.0 : std::pow((double(ior) - 1) / (double(ior) + 1), 2.0);
    material.ks = Vec3f(float(f0)) * (1.0f - metallic) + base * metallic;
    if (ior == 0) file_.ignored.add("KHR_materials_ior ior 0 for refraction (1.5 used)", "material");
    else material.ior = ior;
  }
  mapTransmission(source, name, material);
  noteIgnoredExtensions(source.extensions, {"KHR_materials_emissive_strength", kTransmission, kIor});

  if (pbr.baseColorTexture.index >= 0)
    material.kdTexture = textureIndex(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                                      pbr.baseColorTexture.extensions, true,
                                      name + ".pbrMetallicRoughness.baseColorTexture");
  if (source.emissiveTexture.index >= 0)
    material.emissionTexture = textureIndex(source.emissiveTexture.index, source.emissiveTexture.texCoord,
                                            source.emissiveTexture.extensions, true, name + ".emissiveTexture");
  if (source.normalTexture.index >= 0) {
    material.normalTexture = textureIndex(source.normalTexture.index, source.normalTexture.texCoord,
                                          source.normalTexture.extensions, false, name + ".normalTexture");
    if (source.normalTexture.scale != 1.0) file_.ignored.add("normalTexture.scale other than 1", "material");
  }
  if (pbr.metallicRoughnessTexture.index >= 0) file_.ignored.add("metallicRoughnessTexture", "material");
  if (source.occlusionTexture.index >= 0) file_.ignored.add("occlusionTexture", "material");
  return material;
}

float GltfMaterials::emissiveStrength(const tinygltf::Material& source, const std::string& name) const {
  const auto it = source.extensions.find("KHR_materials_emissive_strength");
  if (it == source.extensions.end() || !it->second.Has("emissiveStrength")) return 1.0f;
  const tinygltf::Value& strength = it->second.Get("emissiveStrength");
  if (!strength.IsNumber() || !(strength.GetNumberAsDouble() >= 0) || !std::isfinite(strength.GetNumberAsDouble()))
    file_.fail(name + ".extensions.KHR_materials_emissive_strength", "emissiveStrength is not a non-negative number");
  return float(strength.GetNumberAsDouble());
}

// KHR_materials_transmission: glTF's dielectric base turns from diffuse into specular
// transmission, tinted by the base colour, by transmissionFactor T. In geri's terms the diffuse
// share base·(1 − m) splits into kd (and ka) = base·(1 − m)·(1 − T) and transparency =
// base·(1 − m)·T, a Whitted dielectric of the material's ior; reflectivity + transparency is
// kept at most 1 per channel, as they split one ray's weight.
void GltfMaterials::mapTransmission(const tinygltf::Material& source, const std::string& name, Material& material) const {
  const tinygltf::Value* transmission = extensionValue(source.extensions, kTransmission);
  if (!transmission) return;
  const std::string element = name + ".extensions." + kTransmission;
  if (!transmission->IsObject()) file_.fail(element, "is not an object");
  if (transmission->Has("transmissionTexture"))
    file_.ignored.add("KHR_materials_transmission.transmissionTexture", "material");
  if (!transmission->Has("transmissionFactor")) return;  // the factor defaults to 0
  const tinygltf::Value& value = transmission->Get("transmissionFactor");
  const double factor = value.IsNumber() ? value.GetNumberAsDouble() : -1;
  if (!(factor >= 0 && factor <= 1)) file_.fail(element, "transmissionFactor is not a number in [0, 1]");
  if (factor == 0) return;
  const Vec3f dielectric = material.kd;  // base·(1 − m)
  material.kd = material.ka = dielectric * float(1 - factor);
  material.transparency = dielectric * float(factor);
  for (int c = 0; c < 3; ++c)
    material.transparency[c] = std::clamp(material.transparency[c], 0.0f, std::max(0.0f, 1.0f - material.reflectivity[c]));
}

// KHR_materials_ior's ior: 0 (the spec's special case, a total reflector) or at least 1.
float GltfMaterials::indexOfRefraction(const tinygltf::Material& source, const std::string& name) const {
  const tinygltf::Value& ior = *extensionValue(source.extensions, kIor);
  const std::string element = name + ".extensions." + kIor;
  if (!ior.IsObject()) file_.fail(element, "is not an object");
  if (!ior.Has("ior")) return 1.5f;
  const tinygltf::Value& value = ior.Get("ior");
  const double v = value.IsNumber() ? value.GetNumberAsDouble() : -1;
  if (!std::isfinite(v) || !(v == 0 || v >= 1)) file_.fail(element, "ior is not 0 or a finite number of at least 1");
  return float(v);
}

// Extensions on a material or texture that geri does not implement: named once in the file's
// ignored features (those the file declares in extensionsUsed are there already).
void GltfMaterials::noteIgnoredExtensions(const Extensions& extensions, const std::vector<std::string>& implemented) {
  for (const auto& [extension, value] : extensions)
    if (std::find(implemented.begin(), implemented.end(), extension) == implemented.end())
      file_.ignored.addOnce("extension " + extension);
}

// The TEXCOORD set a texture reference reads: its texCoord, or KHR_texture_transform's.
int GltfMaterials::referencedSet(int texCoord, const Extensions& extensions, const std::string& user) const {
  int set = texCoord;
  if (const tinygltf::Value* transform = extensionValue(extensions, kTextureTransform);
      transform && transform->IsObject() && transform->Has("texCoord")) {
    const tinygltf::Value& v = transform->Get("texCoord");
    const double d = v.IsNumber() ? v.GetNumberAsDouble() : -1;
    if (!(d >= 0 && d <= 65535 && d == std::floor(d)))
      file_.fail(user + ".extensions." + kTextureTransform, "texCoord is not a non-negative integer");
    set = int(d);
  }
  if (set < 0) file_.fail(user, "texCoord " + std::to_string(set) + " is negative; expected a TEXCOORD set, 0 or more");
  return set;
}

int GltfMaterials::texcoordSet(int gltfMaterial) {
  // A material index out of range is reported by materialIndex.
  if (gltfMaterial < 0 || size_t(gltfMaterial) >= file_.model.materials.size()) return 0;
  if (auto it = texcoordSets_.find(gltfMaterial); it != texcoordSets_.end()) return it->second;
  const tinygltf::Material& source = file_.model.materials[size_t(gltfMaterial)];
  const std::string name = gltfIndexed("materials", size_t(gltfMaterial));
  std::vector<int> sets;
  auto add = [&](int index, int texCoord, const Extensions& extensions, const std::string& user) {
    if (index >= 0) sets.push_back(referencedSet(texCoord, extensions, user));
  };
  const auto& pbr = source.pbrMetallicRoughness;
  add(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, pbr.baseColorTexture.extensions,
      name + ".pbrMetallicRoughness.baseColorTexture");
  add(source.emissiveTexture.index, source.emissiveTexture.texCoord, source.emissiveTexture.extensions,
      name + ".emissiveTexture");
  add(source.normalTexture.index, source.normalTexture.texCoord, source.normalTexture.extensions,
      name + ".normalTexture");
  int set = sets.empty() ? 0 : sets.front();
  if (std::any_of(sets.begin(), sets.end(), [&](int s) { return s != set; })) {
    set = 0;
    file_.ignored.add("textures of one material on different TEXCOORD sets (TEXCOORD_0 used)", "material");
  }
  return texcoordSets_[gltfMaterial] = set;
}

int GltfMaterials::textureIndex(int gltfTexture, int texCoord, const Extensions& extensions, bool colour,
                                const std::string& user) {
  file_.checkIndex(gltfTexture, file_.model.textures.size(), user, "texture");
  referencedSet(texCoord, extensions, user);  // checked; texcoordSet chose the primitive's set
  noteIgnoredExtensions(extensions, {kTextureTransform});
  const tinygltf::Texture& texture = file_.model.textures[size_t(gltfTexture)];
  const std::string textureName = gltfIndexed("textures", size_t(gltfTexture));
  if (texture.source < 0) file_.fail(textureName, "has no source image (or only one given by an extension)");
  file_.checkIndex(texture.source, file_.model.images.size(), textureName, "image");
  noteIgnoredExtensions(texture.extensions, {});
  Texture t;
  t.path = imagePath(size_t(texture.source));
  t.colour = colour;
  if (texture.sampler >= 0) {
    file_.checkIndex(texture.sampler, file_.model.samplers.size(), textureName, "sampler");
    const tinygltf::Sampler& sampler = file_.model.samplers[size_t(texture.sampler)];
    t.wrapU = wrapMode(sampler.wrapS);
    t.wrapV = wrapMode(sampler.wrapT);
  }
  if (const tinygltf::Value* transform = extensionValue(extensions, kTextureTransform))
    t.uvTransform = gltfUvTransform(file_, *transform, user + ".extensions." + kTextureTransform);
  for (size_t i = 0; i < file_.scene.textures.size(); ++i)
    if (file_.scene.textures[i] == t) return int(i);
  file_.scene.textures.push_back(t);
  return int(file_.scene.textures.size() - 1);
}

// An image's file: a URI relative to the glTF file, or the embedded bytes written to the cache.
std::string GltfMaterials::imagePath(size_t i) {
  if (auto it = imagePaths_.find(i); it != imagePaths_.end()) return it->second;
  const tinygltf::Image& image = file_.model.images[i];
  const std::string name = gltfIndexed("images", i);
  std::string path;
  if (!image.uri.empty()) {
    fs::path file = decodeUri(image.uri);
    if (file.is_relative()) file = fs::path(file_.include.path).parent_path() / file;
    path = file.lexically_normal().string();
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) file_.fail(name, "image file \"" + path + "\" does not exist or is not a file");
  } else {
    if (image.image.empty()) file_.fail(name, "has no image data");
    const std::string extension = imageExtension(image.image);
    if (extension.empty())
      file_.fail(name, "embedded image" + (image.mimeType.empty() ? std::string() : " (" + image.mimeType + ")") +
                           " is neither PNG nor JPEG; geri reads embedded PNG and JPEG images");
    path = cacheImage(image.image, extension);
  }
  return imagePaths_[i] = path;
}

}  // namespace geri::detail
