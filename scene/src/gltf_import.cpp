// glTF 2.0 includes, read through tinygltf into geri's scene: one object per mesh primitive,
// Phong materials from the metallic-roughness ones, punctual lights, a camera if asked, and the
// file's animations as moving transform chains. docs/gltf.md lists the mapping.
//
// tinygltf parses the JSON and loads the buffers but checks neither that accessors stay inside
// their buffers nor that indices stay inside the vertex arrays, and hands animation samplers over
// raw: all of that is done here, before a byte is read.
#include "gltf_import.h"

#include "geri/core/error.h"
#include "geri/geometry/pipeline.h"
#include "geri/geometry/gltf_layout.h"
#include "json_reader.h"  // didYouMean, joinQuoted
#include "object_mesh.h"

// Debian ships tinygltf as a shared library with the implementation compiled in.
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <new>
#include <optional>
#include <set>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

namespace geri::detail {

namespace {

using gltf::componentBytes;
using gltf::componentsOf;
using gltf::componentTypeName;
using gltf::typeName;

namespace fs = std::filesystem;

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

// Nodes nested deeper than this are refused: the transform chains are copied per object, and a
// hostile file should not make that quadratic without bound.
constexpr size_t kMaxNodeDepth = 1024;

// Elements an accessor without a bufferView (zeros plus sparse substitutions) may have.
constexpr size_t kMaxZeroAccessorElements = size_t(1) << 24;

// Extensions geri implements; any other one in extensionsRequired stops the import.
const std::vector<std::string> kSupportedExtensions{"KHR_lights_punctual", "KHR_materials_emissive_strength"};

std::string indexed(const std::string& array, size_t i) { return array + "[" + std::to_string(i) + "]"; }

template <class T>
T loadUnaligned(const unsigned char* p) {
  T value;
  std::memcpy(&value, p, sizeof value);
  return value;
}

// One component as a number; normalized integers map to [0, 1] (unsigned) or [−1, 1] (signed)
// by the spec's rules (glTF 2.0, 3.11 "Animations" and 3.7.2.1 "Accessor data types").
double decodeComponent(const unsigned char* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const double v = loadUnaligned<int8_t>(p);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      const double v = loadUnaligned<uint8_t>(p);
      return normalized ? v / 255.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      const double v = loadUnaligned<int16_t>(p);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      const double v = loadUnaligned<uint16_t>(p);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return loadUnaligned<uint32_t>(p);
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return loadUnaligned<float>(p);
  }
  return 0;
}

// An accessor's elements, decoded and bounds-checked: count × components numbers.
struct AccessorValues {
  size_t count = 0;
  int components = 0;
  std::vector<double> values;
  double at(size_t element, int component) const { return values[element * size_t(components) + size_t(component)]; }
};

// What a use of an accessor allows: its element type and component types, and whether integer
// components must be normalized (colours, texture coordinates) or must not be (indices).
struct AccessorUse {
  std::string user;  // the element that refers to it, e.g. meshes[0].primitives[1]
  std::string role;  // e.g. POSITION, indices, input
  int type = TINYGLTF_TYPE_SCALAR;
  std::vector<int> componentTypes;
  bool integersNormalized = false;
};

const std::vector<int> kFloat{TINYGLTF_COMPONENT_TYPE_FLOAT};
const std::vector<int> kUnsignedIntegers{TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                         TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT};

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

// tinygltf's image callback: embedded images keep their encoded bytes (geri reads textures by
// path through OpenImageIO, so they are cached as files later); external ones are used by their
// URI, so their bytes are dropped. Nothing is decoded here.
// tinygltf hands over an embedded image's buffer view without checking that the view lies
// inside its buffer (found by tests/fuzz/fuzz_gltf), so that is checked here against the model
// being loaded (`modelBeingLoaded`, whose buffers and views are parsed before the images).
bool keepEncodedImage(tinygltf::Image* image, const int imageIndex, std::string* error, std::string*, int, int,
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

Vec3f vec3(const std::vector<double>& v) { return Vec3f(float(v[0]), float(v[1]), float(v[2])); }

// glTF stores quaternions as (x, y, z, w).
Quaternion quaternionXyzw(double x, double y, double z, double w) { return Quaternion{w, x, y, z}; }

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

// Features the import leaves out, counted, for one warning per file.
class IgnoredFeatures {
 public:
  void add(const std::string& what, const std::string& unit = "", size_t count = 1) {
    for (Entry& e : entries_)
      if (e.what == what) {
        e.count += count;
        return;
      }
    entries_.push_back({what, unit, count});
  }
  bool empty() const { return entries_.empty(); }
  // "skins (2), morph target weights (1 channel)"
  std::string summary() const {
    std::string s;
    for (const Entry& e : entries_) {
      s += (s.empty() ? "" : ", ") + e.what + " (" + std::to_string(e.count);
      if (!e.unit.empty()) s += " " + e.unit + (e.count == 1 ? "" : "s");
      s += ")";
    }
    return s;
  }

 private:
  struct Entry {
    std::string what, unit;
    size_t count;
  };
  std::vector<Entry> entries_;
};

// The animation channels aimed at one node.
struct NodeAnimation {
  std::optional<Track<3>> translation, scale;
  std::optional<RotationCurve> rotation;
  bool any() const { return translation || scale || rotation; }
};

// One sampler's keys: the times and the output elements (for CUBICSPLINE three per key:
// in-tangent, value, out-tangent).
struct SamplerKeys {
  std::vector<double> times;
  AccessorValues output;
  std::string interpolation;  // STEP, LINEAR or CUBICSPLINE
};

template <int N>
std::array<double, N> outputElement(const AccessorValues& output, size_t element) {
  std::array<double, N> v{};
  for (int c = 0; c < N; ++c) v[size_t(c)] = output.at(element, c);
  return v;
}

// Translation and scale: a track with the sampler's interpolation; CUBICSPLINE tangents are
// value per second, as Interpolation::Hermite takes them.
Track<3> vec3Track(const SamplerKeys& keys) {
  Track<3> track;
  const bool cubic = keys.interpolation == "CUBICSPLINE";
  track.interpolation = cubic ? Interpolation::Hermite
                        : keys.interpolation == "STEP" ? Interpolation::Step
                                                       : Interpolation::Linear;
  for (size_t k = 0; k < keys.times.size(); ++k) {
    Keyframe<3> key;
    key.time = keys.times[k];
    if (cubic) {
      key.inTangent = outputElement<3>(keys.output, 3 * k);
      key.value = outputElement<3>(keys.output, 3 * k + 1);
      key.outTangent = outputElement<3>(keys.output, 3 * k + 2);
    } else {
      key.value = outputElement<3>(keys.output, k);
    }
    track.keys.push_back(key);
  }
  return track;
}

// (x, y, z, w) from the file into geri's (w, x, y, z) component order.
std::array<double, 4> wxyz(const std::array<double, 4>& xyzw) { return {xyzw[3], xyzw[0], xyzw[1], xyzw[2]}; }

// Rotation: keys slerped (LINEAR), held (STEP), or a Hermite spline on the components with the
// file's tangents, normalised after evaluation (CUBICSPLINE), as the spec defines them.
RotationCurve rotationCurve(const SamplerKeys& keys, const Quaternion& nodeRotation) {
  RotationCurve curve;
  curve.kind = RotationCurve::Kind::Keys;
  curve.constant = nodeRotation;
  curve.times = keys.times;
  const bool cubic = keys.interpolation == "CUBICSPLINE";
  curve.interpolation = cubic ? RotationInterpolation::CubicSpline
                        : keys.interpolation == "STEP" ? RotationInterpolation::Step
                                                       : RotationInterpolation::Slerp;
  if (cubic) curve.cubic = Track<4>{Interpolation::Hermite, Extrapolation::Hold, {}};
  for (size_t k = 0; k < keys.times.size(); ++k) {
    const size_t valueElement = cubic ? 3 * k + 1 : k;
    const std::array<double, 4> q = wxyz(outputElement<4>(keys.output, valueElement));
    curve.keys.push_back(Quaternion{q[0], q[1], q[2], q[3]}.normalized());
    if (cubic) {
      Keyframe<4> key;
      key.time = keys.times[k];
      key.inTangent = wxyz(outputElement<4>(keys.output, 3 * k));
      key.value = q;
      key.outTangent = wxyz(outputElement<4>(keys.output, 3 * k + 2));
      curve.cubic->keys.push_back(key);
    }
  }
  return curve;
}

class GltfImporter {
 public:
  GltfImporter(const GltfInclude& include, const tinygltf::Model& model, Scene& scene)
      : include_(include), model_(model), scene_(scene) {}

  void run() {
    checkRequiredExtensions();
    noteIgnoredFileFeatures();
    readAnimations();
    readNodeLayers();
    walkScene();
    if (include_.cameraName || include_.cameraIndex) selectCamera();
    if (!ignored_.empty()) scene_.warnings.push_back(fileName() + ": ignored: " + ignored_.summary());
  }

 private:
  // ---- messages ----------------------------------------------------------------------------

  std::string fileName() const { return fs::path(include_.path).filename().string(); }
  std::string includedFrom() const { return " (included from " + include_.sceneFile + " at " + include_.where + ")"; }

  [[noreturn]] void fail(const std::string& element, const std::string& problem) const {
    throw InputError({include_.path, 0, 0, element}, problem + includedFrom());
  }

  void checkIndex(int index, size_t size, const std::string& user, const std::string& what) const {
    if (index < 0 || size_t(index) >= size)
      fail(user, what + " " + std::to_string(index) + " does not exist; expected an index below " + std::to_string(size));
  }

  // ---- accessors ---------------------------------------------------------------------------

  // The first byte of `count` elements of `elementBytes`, `stride` apart, from `offset` into a
  // buffer view, after checking that all of them lie inside the view and the view inside its buffer.
  const unsigned char* viewBytes(int viewIndex, size_t offset, size_t stride, size_t elementBytes, size_t count,
                                 const std::string& accessorName, const std::string& usedAs) const {
    checkIndex(viewIndex, model_.bufferViews.size(), accessorName, "bufferView");
    const tinygltf::BufferView& view = model_.bufferViews[size_t(viewIndex)];
    const std::string viewName = indexed("bufferViews", size_t(viewIndex));
    checkIndex(view.buffer, model_.buffers.size(), viewName, "buffer");
    const size_t bufferBytes = model_.buffers[size_t(view.buffer)].data.size();
    if (view.byteOffset > bufferBytes || view.byteLength > bufferBytes - view.byteOffset)
      fail(viewName, "bytes " + std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
                         " are out of range of buffers[" + std::to_string(view.buffer) + "], which has " +
                         std::to_string(bufferBytes) + " bytes");
    if (stride < elementBytes)
      fail(viewName, "byteStride " + std::to_string(stride) + " is smaller than the " + std::to_string(elementBytes) +
                         "-byte elements of " + accessorName + usedAs);
    // The last byte needed is offset + stride·(count − 1) + elementBytes, compared without overflow.
    const size_t available = view.byteLength;
    const bool fits = offset <= available && elementBytes <= available - offset &&
                      (count - 1) <= (available - offset - elementBytes) / stride;
    if (!fits)
      fail(accessorName, std::to_string(count) + " elements of " + std::to_string(elementBytes) + " bytes (stride " +
                             std::to_string(stride) + ", offset " + std::to_string(offset) + ") are out of range of " +
                             viewName + ", which has " + std::to_string(available) + " bytes" + usedAs);
    return model_.buffers[size_t(view.buffer)].data.data() + view.byteOffset + offset;
  }

  void checkAccessorKind(const tinygltf::Accessor& accessor, const std::string& name, const AccessorUse& use,
                         const std::string& usedAs) const {
    if (accessor.type != use.type)
      fail(name, "has type " + typeName(accessor.type) + usedAs + "; expected " + typeName(use.type));
    const bool allowed = std::find(use.componentTypes.begin(), use.componentTypes.end(), accessor.componentType) !=
                         use.componentTypes.end();
    const bool integer = accessor.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT;
    if (!allowed || (integer && accessor.normalized != use.integersNormalized)) {
      std::vector<std::string> names;
      for (int t : use.componentTypes) names.push_back(componentTypeName(t));
      std::string expected;
      for (const std::string& n : names) expected += (expected.empty() ? "" : ", ") + n;
      fail(name, "has component type " + componentTypeName(accessor.componentType) +
                     (accessor.normalized ? " (normalized)" : "") + usedAs + "; expected " + expected +
                     (use.componentTypes.size() > 1 ? (use.integersNormalized ? " (integers normalized)"
                                                                             : " (integers not normalized)")
                                                    : ""));
    }
  }

  // Reads an accessor with every byte bounds-checked; sparse accessors are applied on top of
  // their base values (zeros when there is no bufferView).
  AccessorValues readAccessor(int index, const AccessorUse& use) const {
    checkIndex(index, model_.accessors.size(), use.user, use.role + " accessor");
    const tinygltf::Accessor& accessor = model_.accessors[size_t(index)];
    const std::string name = indexed("accessors", size_t(index));
    const std::string usedAs = " (" + use.role + " of " + use.user + ")";
    checkAccessorKind(accessor, name, use, usedAs);

    AccessorValues result;
    result.count = accessor.count;
    result.components = componentsOf(accessor.type);
    if (accessor.count == 0) return result;
    const size_t component = componentBytes(accessor.componentType);
    const size_t elementBytes = component * size_t(result.components);

    if (accessor.bufferView >= 0) {
      checkIndex(accessor.bufferView, model_.bufferViews.size(), name, "bufferView");
      const size_t viewStride = model_.bufferViews[size_t(accessor.bufferView)].byteStride;
      const size_t stride = viewStride != 0 ? viewStride : elementBytes;
      // Checked before anything is allocated, so a count the buffer cannot back costs nothing.
      const unsigned char* data =
          viewBytes(accessor.bufferView, accessor.byteOffset, stride, elementBytes, accessor.count, name, usedAs);
      result.values.assign(accessor.count * size_t(result.components), 0.0);
      for (size_t e = 0; e < accessor.count; ++e)
        for (int c = 0; c < result.components; ++c)
          result.values[e * size_t(result.components) + size_t(c)] =
              decodeComponent(data + e * stride + size_t(c) * component, accessor.componentType, accessor.normalized);
    } else if (!accessor.sparse.isSparse) {
      fail(name, "has neither a bufferView nor sparse values" + usedAs);
    } else {
      // All zeros but for the sparse values: nothing in the file bounds the count, so a limit does.
      if (accessor.count > kMaxZeroAccessorElements)
        fail(name, "count " + std::to_string(accessor.count) + " is more than the " +
                       std::to_string(kMaxZeroAccessorElements) + " elements geri accepts without a bufferView" +
                       usedAs);
      result.values.assign(accessor.count * size_t(result.components), 0.0);
    }
    if (accessor.sparse.isSparse) applySparse(accessor, name, usedAs, result);
    for (double v : result.values)
      if (!std::isfinite(v)) fail(name, "holds a value that is not finite" + usedAs);
    return result;
  }

  void applySparse(const tinygltf::Accessor& accessor, const std::string& name, const std::string& usedAs,
                   AccessorValues& result) const {
    const auto& sparse = accessor.sparse;
    if (sparse.count < 0 || size_t(sparse.count) > accessor.count)
      fail(name, "sparse.count " + std::to_string(sparse.count) + " is out of range; the accessor has " +
                     std::to_string(accessor.count) + " elements");
    if (sparse.count == 0) return;
    const int indexType = sparse.indices.componentType;
    if (std::find(kUnsignedIntegers.begin(), kUnsignedIntegers.end(), indexType) == kUnsignedIntegers.end())
      fail(name + ".sparse.indices", "has component type " + componentTypeName(indexType) +
                                         "; expected UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    const size_t count = size_t(sparse.count);
    const size_t indexBytes = componentBytes(indexType);
    const unsigned char* indices = viewBytes(sparse.indices.bufferView, size_t(std::max(0, sparse.indices.byteOffset)),
                                             indexBytes, indexBytes, count, name + ".sparse.indices", usedAs);
    const size_t component = componentBytes(accessor.componentType);
    const size_t elementBytes = component * size_t(result.components);
    const unsigned char* values = viewBytes(sparse.values.bufferView, size_t(std::max(0, sparse.values.byteOffset)),
                                            elementBytes, elementBytes, count, name + ".sparse.values", usedAs);
    for (size_t k = 0; k < count; ++k) {
      const double target = decodeComponent(indices + k * indexBytes, indexType, false);
      if (target >= double(accessor.count))
        fail(name + ".sparse.indices", "index " + std::to_string(size_t(target)) + " out of range, accessor has " +
                                           std::to_string(accessor.count) + " elements");
      for (int c = 0; c < result.components; ++c)
        result.values[size_t(target) * size_t(result.components) + size_t(c)] =
            decodeComponent(values + k * elementBytes + size_t(c) * component, accessor.componentType,
                            accessor.normalized);
    }
  }

  // ---- the file as a whole -----------------------------------------------------------------

  void checkRequiredExtensions() const {
    for (const std::string& extension : model_.extensionsRequired)
      if (std::find(kSupportedExtensions.begin(), kSupportedExtensions.end(), extension) == kSupportedExtensions.end())
        fail("extensionsRequired", "the file requires extension " + extension +
                                       ", which geri does not implement; geri implements " +
                                       joinQuoted(kSupportedExtensions));
  }

  void noteIgnoredFileFeatures() {
    if (!model_.skins.empty()) ignored_.add("skins", "", model_.skins.size());
    for (const std::string& extension : model_.extensionsUsed)
      if (std::find(kSupportedExtensions.begin(), kSupportedExtensions.end(), extension) == kSupportedExtensions.end())
        ignored_.add("extension " + extension);
    for (const tinygltf::Camera& camera : model_.cameras)
      if (camera.type == "orthographic") ignored_.add("orthographic cameras");
  }

  // ---- animations --------------------------------------------------------------------------

  SamplerKeys readSampler(size_t animation, int samplerIndex, const std::string& channelName, const std::string& path) {
    const tinygltf::Animation& a = model_.animations[animation];
    checkIndex(samplerIndex, a.samplers.size(), channelName, "sampler");
    const tinygltf::AnimationSampler& sampler = a.samplers[size_t(samplerIndex)];
    const std::string name = indexed(indexed("animations", animation) + ".samplers", size_t(samplerIndex));
    SamplerKeys keys;
    keys.interpolation = sampler.interpolation.empty() ? "LINEAR" : sampler.interpolation;
    if (keys.interpolation != "LINEAR" && keys.interpolation != "STEP" && keys.interpolation != "CUBICSPLINE")
      fail(name, "interpolation \"" + keys.interpolation + "\" is not one of \"LINEAR\", \"STEP\", \"CUBICSPLINE\"");

    const AccessorValues input = readAccessor(sampler.input, {name, "input", TINYGLTF_TYPE_SCALAR, kFloat, false});
    if (input.count == 0) fail(name, "has no keys");
    keys.times = input.values;
    for (size_t k = 1; k < keys.times.size(); ++k)
      if (!(keys.times[k] > keys.times[k - 1]))
        fail(name, "input times are not strictly increasing at key " + std::to_string(k) + " (" +
                       std::to_string(keys.times[k - 1]) + " then " + std::to_string(keys.times[k]) + ")");

    AccessorUse output{name, "output", TINYGLTF_TYPE_VEC3, kFloat, false};
    if (path == "rotation") {
      output.type = TINYGLTF_TYPE_VEC4;
      output.componentTypes = {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
      output.integersNormalized = true;
    }
    keys.output = readAccessor(sampler.output, output);
    const size_t perKey = keys.interpolation == "CUBICSPLINE" ? 3 : 1;
    if (keys.output.count != perKey * keys.times.size())
      fail(name, "output has " + std::to_string(keys.output.count) + " elements; expected " +
                     std::to_string(perKey * keys.times.size()) + " for " + std::to_string(keys.times.size()) + " " +
                     keys.interpolation + " keys");
    return keys;
  }

  void readAnimations() {
    animations_.assign(model_.nodes.size(), NodeAnimation{});
    for (size_t a = 0; a < model_.animations.size(); ++a) {
      const tinygltf::Animation& animation = model_.animations[a];
      for (size_t c = 0; c < animation.channels.size(); ++c) {
        const tinygltf::AnimationChannel& channel = animation.channels[c];
        const std::string name = indexed(indexed("animations", a) + ".channels", c);
        if (channel.target_path == "weights") {
          ignored_.add("morph target weights", "channel");
          continue;
        }
        if (channel.target_path != "translation" && channel.target_path != "rotation" && channel.target_path != "scale")
          fail(name, "target path \"" + channel.target_path +
                         "\" is not one of \"translation\", \"rotation\", \"scale\", \"weights\"");
        checkIndex(channel.target_node, model_.nodes.size(), name, "target node");
        const SamplerKeys keys = readSampler(a, channel.sampler, name, channel.target_path);
        NodeAnimation& target = animations_[size_t(channel.target_node)];
        if (!model_.nodes[size_t(channel.target_node)].matrix.empty())
          fail(name, "animates nodes[" + std::to_string(channel.target_node) +
                         "], which has a matrix; glTF animates only nodes given by translation, rotation, scale");
        const bool taken = channel.target_path == "translation" ? target.translation.has_value()
                           : channel.target_path == "scale"     ? target.scale.has_value()
                                                                : target.rotation.has_value();
        if (taken) {
          ignored_.add("channels animating a property another channel animates already", "channel");
          continue;
        }
        if (channel.target_path == "translation") target.translation = vec3Track(keys);
        else if (channel.target_path == "scale") target.scale = vec3Track(keys);
        else target.rotation = rotationCurve(keys, Quaternion{});
      }
    }
  }

  // ---- nodes -------------------------------------------------------------------------------

  void requireNumbers(const std::vector<double>& values, size_t expected, const std::string& node,
                      const char* what) const {
    if (values.size() != expected)
      fail(node, std::string(what) + " has " + std::to_string(values.size()) + " numbers; expected " +
                     std::to_string(expected));
    for (double v : values)
      if (!std::isfinite(v)) fail(node, std::string(what) + " holds a number that is not finite");
  }

  // The node's own translation, rotation and scale, checked (identity for those not given).
  void nodeTrs(size_t n, Vec3f& translation, Quaternion& rotation, Vec3f& scale) const {
    const tinygltf::Node& node = model_.nodes[n];
    const std::string name = indexed("nodes", n);
    translation = Vec3f(0.0f);
    rotation = Quaternion{};
    scale = Vec3f(1.0f);
    if (!node.translation.empty()) {
      requireNumbers(node.translation, 3, name, "translation");
      translation = vec3(node.translation);
    }
    if (!node.rotation.empty()) {
      requireNumbers(node.rotation, 4, name, "rotation");
      const auto& q = node.rotation;
      if (q[0] == 0 && q[1] == 0 && q[2] == 0 && q[3] == 0)
        fail(name, "rotation is the zero quaternion; expected a unit quaternion (x, y, z, w)");
      rotation = quaternionXyzw(q[0], q[1], q[2], q[3]).normalized();
    }
    if (!node.scale.empty()) {
      requireNumbers(node.scale, 3, name, "scale");
      scale = vec3(node.scale);
    }
  }

  // A still node's layer is its matrix (from `matrix`, or T·R·S); an animated one's holds the
  // curves, with the node's own values as constants for what no channel animates.
  TransformLayer nodeLayer(size_t n) const {
    const tinygltf::Node& node = model_.nodes[n];
    TransformLayer layer;
    if (!node.matrix.empty()) {
      requireNumbers(node.matrix, 16, indexed("nodes", n), "matrix");
      std::array<double, 16> rowMajor;  // glTF matrices are column-major
      for (size_t row = 0; row < 4; ++row)
        for (size_t column = 0; column < 4; ++column) rowMajor[row * 4 + column] = node.matrix[column * 4 + row];
      layer.matrix = Transform(rowMajor);
      return layer;
    }
    Vec3f translation, scale;
    Quaternion rotation;
    nodeTrs(n, translation, rotation, scale);
    const NodeAnimation& animation = animations_[n];
    if (!animation.any()) {
      layer.matrix = Transform::translate(translation) *
                     Transform::rotateQuaternion(rotation.w, rotation.x, rotation.y, rotation.z) *
                     Transform::scale(scale);
      return layer;
    }
    layer.translate.constant = translation;
    layer.translate.track = animation.translation;
    layer.scale.constant = scale;
    layer.scale.track = animation.scale;
    if (animation.rotation) layer.rotate = *animation.rotation;
    layer.rotate.constant = rotation;
    return layer;
  }

  void readNodeLayers() {
    for (size_t n = 0; n < model_.nodes.size(); ++n) nodeLayers_.push_back(nodeLayer(n));
  }

  std::vector<int> sceneRoots() {
    if (model_.scenes.empty()) {
      if (!model_.nodes.empty()) ignored_.add("nodes outside any scene (the file has no scenes)", "node", model_.nodes.size());
      return {};
    }
    const int chosen = model_.defaultScene >= 0 ? model_.defaultScene : 0;
    checkIndex(chosen, model_.scenes.size(), "scene", "scene");
    const std::vector<int>& roots = model_.scenes[size_t(chosen)].nodes;
    for (int root : roots) checkIndex(root, model_.nodes.size(), indexed("scenes", size_t(chosen)), "node");
    return roots;
  }

  // Depth first, children in file order, without recursion (a hostile depth cannot overflow the
  // stack); every node may be entered once, which rules out cycles and shared subtrees.
  void walkScene() {
    parent_.assign(model_.nodes.size(), -1);
    std::vector<char> visited(model_.nodes.size(), 0);
    std::vector<size_t> depth(model_.nodes.size(), 0);
    const std::vector<int> roots = sceneRoots();
    std::vector<int> pending(roots.rbegin(), roots.rend());
    while (!pending.empty()) {
      const size_t n = size_t(pending.back());
      pending.pop_back();
      const std::string name = indexed("nodes", n);
      if (visited[n])
        fail(name, "is reached twice (it has two parents, is its own ancestor or is listed twice); expected the "
                   "nodes to form trees");
      visited[n] = 1;
      const tinygltf::Node& node = model_.nodes[n];
      if (node.mesh != -1) addMeshObjects(n);
      if (node.camera != -1) {
        checkIndex(node.camera, model_.cameras.size(), name, "camera");
        cameraNodes_.emplace(node.camera, int(n));  // the first node in scene order keeps the camera
      }
      addLight(n);
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) {
        checkIndex(*it, model_.nodes.size(), name, "child node");
        if (depth[n] + 1 > kMaxNodeDepth)
          fail(name, "nodes are nested more than " + std::to_string(kMaxNodeDepth) + " deep");
        if (!visited[size_t(*it)]) {
          parent_[size_t(*it)] = int(n);
          depth[size_t(*it)] = depth[n] + 1;
        }
        pending.push_back(*it);
      }
    }
  }

  // The include's transform, then the node's ancestors from the root down, then the node itself.
  Placement placementOf(size_t n) const {
    std::vector<TransformLayer> reversed;
    for (int k = int(n); k >= 0; k = parent_[size_t(k)]) reversed.push_back(nodeLayers_[size_t(k)]);
    Placement placement;
    placement.layers.push_back(include_.placement);
    placement.layers.insert(placement.layers.end(), reversed.rbegin(), reversed.rend());
    return placement;
  }

  std::string nodeName(size_t n) const {
    return model_.nodes[n].name.empty() ? "node#" + std::to_string(n) : model_.nodes[n].name;
  }

  // ---- meshes ------------------------------------------------------------------------------

  // The corner order of a primitive's triangles, from its (possibly implicit) vertex list.
  std::vector<uint32_t> triangleCorners(int mode, const std::vector<uint32_t>& v) const {
    std::vector<uint32_t> corners;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      corners.assign(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 3 * 3));
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      // Every other triangle of a strip is turned round to keep one winding (glTF 2.0, 3.7.2.1).
      for (size_t i = 0; i + 2 < v.size(); ++i) {
        const bool odd = i % 2 == 1;
        corners.insert(corners.end(), {v[i], v[odd ? i + 2 : i + 1], v[odd ? i + 1 : i + 2]});
      }
    } else {  // fan
      for (size_t i = 0; i + 2 < v.size(); ++i) corners.insert(corners.end(), {v[i + 1], v[i + 2], v[0]});
    }
    return corners;
  }

  std::vector<uint32_t> primitiveVertices(const tinygltf::Primitive& primitive, const std::string& name,
                                          size_t vertexCount) const {
    std::vector<uint32_t> vertices;
    if (primitive.indices < 0) {
      for (size_t v = 0; v < vertexCount; ++v) vertices.push_back(uint32_t(v));
      return vertices;
    }
    const AccessorValues indices =
        readAccessor(primitive.indices, {name, "indices", TINYGLTF_TYPE_SCALAR, kUnsignedIntegers, false});
    for (size_t i = 0; i < indices.count; ++i) {
      const double index = indices.values[i];
      if (index >= double(vertexCount))
        fail(name, "index " + std::to_string(uint64_t(index)) + " out of range, accessor has " +
                       std::to_string(vertexCount) + " vertices");
      vertices.push_back(uint32_t(index));
    }
    return vertices;
  }

  int attributeAccessor(const tinygltf::Primitive& primitive, const char* attribute) const {
    const auto it = primitive.attributes.find(attribute);
    return it == primitive.attributes.end() ? -1 : it->second;
  }

  // The primitive as a polygon mesh in its node's space: positions, normals, uvs (v flipped:
  // glTF's t runs down the image, geri's v up), triangles.
  PolygonMesh primitiveMesh(const tinygltf::Primitive& primitive, const std::string& name) const {
    const int positionIndex = attributeAccessor(primitive, "POSITION");
    if (positionIndex < 0) fail(name, "has no POSITION attribute");
    const AccessorValues positions = readAccessor(positionIndex, {name, "POSITION", TINYGLTF_TYPE_VEC3, kFloat, false});
    PolygonMesh mesh;
    for (size_t v = 0; v < positions.count; ++v)
      mesh.positions.push_back(Vec3f(float(positions.at(v, 0)), float(positions.at(v, 1)), float(positions.at(v, 2))));

    const auto sameCount = [&](const AccessorValues& a, const char* role) {
      if (a.count != positions.count)
        fail(name, std::string(role) + " has " + std::to_string(a.count) + " elements; expected one per vertex (" +
                       std::to_string(positions.count) + ")");
    };
    if (const int normalIndex = attributeAccessor(primitive, "NORMAL"); normalIndex >= 0) {
      const AccessorValues normals = readAccessor(normalIndex, {name, "NORMAL", TINYGLTF_TYPE_VEC3, kFloat, false});
      sameCount(normals, "NORMAL");
      for (size_t v = 0; v < normals.count; ++v)
        mesh.normals.values.push_back(Vec3f(float(normals.at(v, 0)), float(normals.at(v, 1)), float(normals.at(v, 2))));
    }
    if (const int uvIndex = attributeAccessor(primitive, "TEXCOORD_0"); uvIndex >= 0) {
      const AccessorValues uvs = readAccessor(
          uvIndex, {name, "TEXCOORD_0", TINYGLTF_TYPE_VEC2,
                    {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                    true});
      sameCount(uvs, "TEXCOORD_0");
      for (size_t v = 0; v < uvs.count; ++v) mesh.uvs.values.push_back(Vec2f{float(uvs.at(v, 0)), float(1.0 - uvs.at(v, 1))});
    }

    const int mode = primitive.mode == -1 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
    mesh.faceIndices = triangleCorners(mode, primitiveVertices(primitive, name, positions.count));
    mesh.faceSizes.assign(mesh.faceIndices.size() / 3, 3);
    return mesh;
  }

  // The primitive through the geometry stage's validation, once however many nodes use it;
  // nullptr for primitives that are skipped (points, lines, nothing left after repair).
  const PolygonMesh* preparedPrimitive(size_t meshIndex, size_t p) {
    const auto key = std::make_pair(meshIndex, p);
    if (auto it = primitives_.find(key); it != primitives_.end()) return it->second ? &*it->second : nullptr;
    std::optional<PolygonMesh>& slot = primitives_[key];
    const tinygltf::Primitive& primitive = model_.meshes[meshIndex].primitives[p];
    const std::string name = indexed(indexed("meshes", meshIndex) + ".primitives", p);
    const int mode = primitive.mode == -1 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
    if (mode < TINYGLTF_MODE_POINTS || mode > TINYGLTF_MODE_TRIANGLE_FAN)
      fail(name, "mode " + std::to_string(mode) + " is not a glTF primitive mode (0 to 6)");
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      ignored_.add("point and line primitives", "primitive");
      return nullptr;
    }
    if (!primitive.targets.empty()) ignored_.add("morph targets", "primitive");
    const PolygonMesh raw = primitiveMesh(primitive, name);
    MeshValidation validation;
    PolygonMesh prepared;
    try {
      prepared = prepareMesh(raw, include_.path, &validation);
    } catch (const InputError& e) {
      fail(name, e.problem());
    }
    if (validation.repaired()) scene_.warnings.push_back(include_.path + ": " + name + ": " + validation.summary());
    if (prepared.faceCount() == 0) {
      scene_.warnings.push_back(include_.path + ": " + name + ": no triangles left to render; skipped");
      return nullptr;
    }
    slot = std::move(prepared);
    return &*slot;
  }

  void addMeshObjects(size_t n) {
    const tinygltf::Node& node = model_.nodes[n];
    checkIndex(node.mesh, model_.meshes.size(), indexed("nodes", n), "mesh");
    const size_t meshIndex = size_t(node.mesh);
    const Placement placement = placementOf(n);
    const auto& primitives = model_.meshes[meshIndex].primitives;
    for (size_t p = 0; p < primitives.size(); ++p) {
      const PolygonMesh* mesh = preparedPrimitive(meshIndex, p);
      if (!mesh) continue;
      Object object;
      object.name = nodeName(n) + "/" + std::to_string(p);
      object.placement = placement;
      object.worldFromObject = placement.at(0);
      setObjectMesh(object, *mesh);
      object.material = materialIndex(primitives[p].material, indexed(indexed("meshes", meshIndex) + ".primitives", p));
      object.mesh.triangleMaterials.assign(object.mesh.triangleCount(), object.material);
      scene_.objects.push_back(std::move(object));
    }
  }

  // ---- materials and textures --------------------------------------------------------------

  std::string materialPrefix() const { return fs::path(include_.path).stem().string() + "/"; }

  int materialIndex(int gltfMaterial, const std::string& user) {
    if (gltfMaterial != -1) checkIndex(gltfMaterial, model_.materials.size(), user, "material");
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
    scene_.materials.push_back(material);
    return materials_[gltfMaterial] = int(scene_.materials.size() - 1);
  }

  // Metallic-roughness to Phong (docs/gltf.md): metals reflect their base colour specularly and
  // have no diffuse part, dielectrics a 4 % white highlight; the highlight's width follows the
  // GGX roughness α = roughness² through the Blinn-Phong exponent 2/α² − 2 (Walter et al. 2007,
  // "Microfacet models for refraction through rough surfaces").
  Material phongMaterial(size_t m) {
    const tinygltf::Material& source = model_.materials[m];
    const std::string name = indexed("materials", m);
    const auto& pbr = source.pbrMetallicRoughness;
    requireNumbers(pbr.baseColorFactor, 4, name, "pbrMetallicRoughness.baseColorFactor");
    if (!std::isfinite(pbr.metallicFactor) || !std::isfinite(pbr.roughnessFactor))
      fail(name, "metallicFactor or roughnessFactor is not finite");
    Material material;
    material.name = materialPrefix() + (source.name.empty() ? name : source.name);
    const Vec3f base = vec3(pbr.baseColorFactor);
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
      requireNumbers(source.emissiveFactor, 3, name, "emissiveFactor");
      material.emission = vec3(source.emissiveFactor) * emissiveStrength(source, name);
    }
    if (source.alphaMode == "BLEND") material.opacity = std::clamp(float(pbr.baseColorFactor[3]), 0.0f, 1.0f);
    else if (source.alphaMode == "MASK") ignored_.add("alphaMode MASK", "material");

    if (pbr.baseColorTexture.index >= 0)
      material.kdTexture = textureIndex(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, true,
                                        name + ".pbrMetallicRoughness.baseColorTexture");
    if (source.emissiveTexture.index >= 0)
      material.emissionTexture = textureIndex(source.emissiveTexture.index, source.emissiveTexture.texCoord, true,
                                              name + ".emissiveTexture");
    if (source.normalTexture.index >= 0) {
      material.normalTexture = textureIndex(source.normalTexture.index, source.normalTexture.texCoord, false,
                                            name + ".normalTexture");
      if (source.normalTexture.scale != 1.0) ignored_.add("normalTexture.scale other than 1", "material");
    }
    if (pbr.metallicRoughnessTexture.index >= 0) ignored_.add("metallicRoughnessTexture", "material");
    if (source.occlusionTexture.index >= 0) ignored_.add("occlusionTexture", "material");
    return material;
  }

  float emissiveStrength(const tinygltf::Material& source, const std::string& name) const {
    const auto it = source.extensions.find("KHR_materials_emissive_strength");
    if (it == source.extensions.end() || !it->second.Has("emissiveStrength")) return 1.0f;
    const tinygltf::Value& strength = it->second.Get("emissiveStrength");
    if (!strength.IsNumber() || !(strength.GetNumberAsDouble() >= 0) || !std::isfinite(strength.GetNumberAsDouble()))
      fail(name + ".extensions.KHR_materials_emissive_strength", "emissiveStrength is not a non-negative number");
    return float(strength.GetNumberAsDouble());
  }

  static TextureWrap wrapMode(int glWrap) {
    switch (glWrap) {
      case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return TextureWrap::Clamp;
      case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return TextureWrap::Mirror;
      default: return TextureWrap::Repeat;
    }
  }

  int textureIndex(int gltfTexture, int texCoord, bool colour, const std::string& user) {
    checkIndex(gltfTexture, model_.textures.size(), user, "texture");
    if (texCoord != 0) ignored_.add("texture coordinate sets other than TEXCOORD_0", "texture reference");
    const tinygltf::Texture& texture = model_.textures[size_t(gltfTexture)];
    const std::string textureName = indexed("textures", size_t(gltfTexture));
    if (texture.source < 0) fail(textureName, "has no source image (or only one given by an extension)");
    checkIndex(texture.source, model_.images.size(), textureName, "image");
    Texture t;
    t.path = imagePath(size_t(texture.source));
    t.colour = colour;
    if (texture.sampler >= 0) {
      checkIndex(texture.sampler, model_.samplers.size(), textureName, "sampler");
      const tinygltf::Sampler& sampler = model_.samplers[size_t(texture.sampler)];
      t.wrap = wrapMode(sampler.wrapS);
      if (sampler.wrapT != sampler.wrapS) ignored_.add("wrapT differing from wrapS (wrapS is used)", "sampler");
    }
    for (size_t i = 0; i < scene_.textures.size(); ++i)
      if (scene_.textures[i].path == t.path && scene_.textures[i].colour == t.colour && scene_.textures[i].wrap == t.wrap)
        return int(i);
    scene_.textures.push_back(t);
    return int(scene_.textures.size() - 1);
  }

  // An image's file: a URI relative to the glTF file, or the embedded bytes written to the cache.
  std::string imagePath(size_t i) {
    if (auto it = imagePaths_.find(i); it != imagePaths_.end()) return it->second;
    const tinygltf::Image& image = model_.images[i];
    const std::string name = indexed("images", i);
    std::string path;
    if (!image.uri.empty()) {
      fs::path file = decodeUri(image.uri);
      if (file.is_relative()) file = fs::path(include_.path).parent_path() / file;
      path = file.lexically_normal().string();
      std::error_code ec;
      if (!fs::is_regular_file(path, ec)) fail(name, "image file \"" + path + "\" does not exist or is not a file");
    } else {
      if (image.image.empty()) fail(name, "has no image data");
      const std::string extension = imageExtension(image.image);
      if (extension.empty())
        fail(name, "embedded image" + (image.mimeType.empty() ? std::string() : " (" + image.mimeType + ")") +
                       " is neither PNG nor JPEG; geri reads embedded PNG and JPEG images");
      path = cacheImage(image.image, extension);
    }
    return imagePaths_[i] = path;
  }

  // ---- lights ------------------------------------------------------------------------------

  void addLight(size_t n) {
    const tinygltf::Node& node = model_.nodes[n];
    const auto it = node.extensions.find("KHR_lights_punctual");
    if (it == node.extensions.end()) return;
    const std::string name = indexed("nodes", n) + ".extensions.KHR_lights_punctual";
    if (!it->second.Has("light") || !it->second.Get("light").IsNumber()) fail(name, "has no light index");
    const int index = it->second.Get("light").GetNumberAsInt();
    checkIndex(index, model_.lights.size(), name, "light");
    const tinygltf::Light& source = model_.lights[size_t(index)];
    const std::string lightName = "extensions.KHR_lights_punctual.lights[" + std::to_string(index) + "]";

    Light light;
    if (source.type == "point") light.type = LightType::Point;
    else if (source.type == "spot") light.type = LightType::Spot;
    else if (source.type == "directional") light.type = LightType::Directional;
    else fail(lightName, "type \"" + source.type + "\" is not one of \"point\", \"spot\", \"directional\"");
    Vec3f colour(1.0f);
    if (!source.color.empty()) {
      requireNumbers(source.color, 3, lightName, "color");
      colour = vec3(source.color);
    }
    if (!std::isfinite(source.intensity) || source.intensity < 0)
      fail(lightName, "intensity is not a non-negative number");
    light.intensity = colour * float(source.intensity) * include_.lightScale;
    if (light.type == LightType::Spot) {
      const double inner = source.spot.innerConeAngle, outer = source.spot.outerConeAngle;
      if (!(inner >= 0 && inner < outer && outer <= 3.14159265358979323846 / 2))
        fail(lightName, "spot cone angles (inner " + std::to_string(inner) + ", outer " + std::to_string(outer) +
                            ") must satisfy 0 <= inner < outer <= pi/2");
      light.innerAngle = float(inner * kDegreesPerRadian);
      light.outerAngle = float(outer * kDegreesPerRadian);
    }
    if (source.range > 0) ignored_.add("light range", "light");

    LightMotion motion;
    motion.placement = placementOf(n);
    const Transform world = motion.placement->at(0);
    light.position = world.applyToPoint(Vec3f(0.0f));
    const Vec3f direction = world.applyToVector(Vec3f(0, 0, -1));
    if (length(direction) > 0) light.direction = normalize(direction);
    scene_.lights.push_back(light);
    scene_.lightMotions.resize(scene_.lights.size());
    scene_.lightMotions.back() = std::move(motion);
  }

  // ---- camera ------------------------------------------------------------------------------

  std::string cameraLabel(size_t c) const {
    return model_.cameras[c].name.empty() ? indexed("cameras", c) : model_.cameras[c].name;
  }

  [[noreturn]] void failCamera(const std::string& problem) const {
    throw InputError({include_.sceneFile, 0, 0, include_.where + ".camera"}, problem);
  }

  size_t chosenCamera() const {
    const size_t count = model_.cameras.size();
    if (include_.cameraIndex) {
      if (size_t(*include_.cameraIndex) >= count)
        failCamera("camera index " + std::to_string(*include_.cameraIndex) + " is out of range; " + include_.path +
                   " has " + std::to_string(count) + " camera" + (count == 1 ? "" : "s"));
      return size_t(*include_.cameraIndex);
    }
    std::vector<std::string> names;
    for (size_t c = 0; c < count; ++c) {
      if (model_.cameras[c].name == *include_.cameraName) return c;
      names.push_back(cameraLabel(c));
    }
    failCamera("no camera named \"" + *include_.cameraName + "\" in " + include_.path +
               didYouMean(*include_.cameraName, names) +
               (names.empty() ? "; the file has no cameras" : "; its cameras are " + joinQuoted(names)));
  }

  void selectCamera() {
    const size_t c = chosenCamera();
    const tinygltf::Camera& camera = model_.cameras[c];
    const std::string label = "camera \"" + cameraLabel(c) + "\" (cameras[" + std::to_string(c) + "])";
    if (camera.type != "perspective")
      failCamera(label + " of " + include_.path + " is " + camera.type + "; geri renders perspective cameras only");
    const double yfov = camera.perspective.yfov;
    if (!(yfov > 0 && yfov < 3.14159265358979323846))
      fail(indexed("cameras", c), "perspective.yfov " + std::to_string(yfov) + " is not in (0, pi) radians");
    const auto node = cameraNodes_.find(int(c));
    if (node == cameraNodes_.end())
      failCamera(label + " of " + include_.path + " is used by no node of the scene, so it has no place");
    const Placement placement = placementOf(size_t(node->second));
    const Transform world = placement.at(0);
    Camera& out = scene_.camera;
    out.position = world.applyToPoint(Vec3f(0.0f));
    out.lookAt = out.position + normalize(world.applyToVector(Vec3f(0, 0, -1)));
    out.up = world.applyToVector(Vec3f(0, 1, 0));
    out.fovY = float(yfov * kDegreesPerRadian);
    scene_.cameraMotion.placement = placement;
  }

  const GltfInclude& include_;
  const tinygltf::Model& model_;
  Scene& scene_;
  IgnoredFeatures ignored_;
  std::vector<NodeAnimation> animations_;  // per node
  std::vector<TransformLayer> nodeLayers_;  // per node
  std::vector<int> parent_;                 // per node, −1 for roots and nodes outside the scene
  std::map<int, int> cameraNodes_;          // camera index → the first scene node using it
  std::map<std::pair<size_t, size_t>, std::optional<PolygonMesh>> primitives_;  // (mesh, primitive)
  std::map<int, int> materials_;            // glTF material (−1: none) → scene material
  std::map<size_t, std::string> imagePaths_;
};

bool isBinaryGltf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  return in.gcount() == 4 && std::memcmp(magic, "glTF", 4) == 0;
}

}  // namespace

void importGltf(const GltfInclude& include, Scene& scene) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  loader.SetImageLoader(&keepEncodedImage, &model);
  std::string errors, warnings;
  bool ok = false;
  const bool binary = isBinaryGltf(include.path);
  const std::string includedFrom = " (included from " + include.sceneFile + " at " + include.where + ")";
  const std::string problem = gltf::containerProblem(include.path, binary);
  if (!problem.empty()) throw InputError({include.path, 0, 0, ""}, problem + includedFrom);
  try {
    ok = binary ? loader.LoadBinaryFromFile(&model, &errors, &warnings, include.path)
                : loader.LoadASCIIFromFile(&model, &errors, &warnings, include.path);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    // tinygltf reports through `errors`, but its JSON library may still throw on odd input.
    errors = e.what();
    ok = false;
  }
  errors = trimmed(errors);
  warnings = trimmed(warnings);
  if (!ok || !errors.empty()) {
    std::string message = errors.empty() ? "tinygltf could not read the file" : errors;
    if (!warnings.empty()) message += "; " + warnings;
    throw InputError({include.path, 0, 0, ""}, message + includedFrom);
  }
  if (!warnings.empty()) scene.warnings.push_back(include.path + ": " + warnings);
  GltfImporter(include, model, scene).run();
}

}  // namespace geri::detail
