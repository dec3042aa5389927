#include "geri/geometry/gltf_primitive.h"

#include "geri/core/error.h"
#include "geri/geometry/gltf_layout.h"
#include "gltf_draco.h"
#include "gltf_meshopt.h"

// Debian ships tinygltf as a shared library with the implementation compiled in.
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <utility>

namespace geri::gltf {

struct GltfSource::Decoded {
  std::map<size_t, std::vector<unsigned char>> views;      // meshopt buffer views, decoded
  std::map<size_t, std::vector<unsigned char>> accessors;  // accessors of Draco primitives, tightly packed
  std::set<std::pair<size_t, size_t>> dracoPrimitives;     // (mesh, primitive) decoded into `accessors`
};

const std::vector<std::string>& geometryExtensions() {
  static const std::vector<std::string> extensions{"KHR_draco_mesh_compression", "EXT_meshopt_compression",
                                                   "KHR_meshopt_compression", "KHR_mesh_quantization"};
  return extensions;
}

namespace {

constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";

// Elements an accessor without a bufferView (zeros plus sparse substitutions) may have: nothing
// in the file bounds its count, so a limit does.
constexpr size_t kMaxZeroAccessorElements = size_t(1) << 24;

const std::vector<int> kUnsignedIntegers{TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                         TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT};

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

// How messages name an extension object of an element: "bufferViews[2].extensions.X" or
// "buffer view 2 (X)".
std::string extensionElement(const GltfSource& source, const std::string& element, const char* name) {
  return source.names() == ElementNames::JsonPaths ? element + ".extensions." + name
                                                   : element + " (" + name + ")";
}

const tinygltf::Value* extensionObject(const tinygltf::ExtensionMap& extensions, const char* name) {
  const auto it = extensions.find(name);
  return it == extensions.end() || !it->second.IsObject() ? nullptr : &it->second;
}

// A non-negative integer member of an extension object; `fallback` when absent.
size_t extensionCount(const GltfSource& source, const tinygltf::Value& object, const char* key,
                      const std::string& element, bool required, size_t fallback = 0) {
  if (!object.Has(key)) {
    if (required) source.fail(element, std::string("has no ") + key + "; the extension requires it");
    return fallback;
  }
  const tinygltf::Value& value = object.Get(key);
  const double number = value.IsNumber() || value.IsInt() ? value.GetNumberAsDouble() : -1.0;
  if (!(number >= 0 && number <= 9.0e15) || number != std::floor(number))
    source.fail(element, std::string(key) + " is not a non-negative integer");
  return size_t(number);
}

std::string extensionString(const tinygltf::Value& object, const char* key, const std::string& fallback) {
  return object.Has(key) && object.Get(key).IsString() ? object.Get(key).Get<std::string>() : fallback;
}

struct ViewData {
  const unsigned char* bytes = nullptr;
  size_t size = 0;
};

// The bytes `size` from `offset` of buffer `bufferIndex`, checked to lie inside it; `element`
// names what reads them in messages.
ViewData bufferSlice(const GltfSource& source, int bufferIndex, size_t offset, size_t size, const std::string& element,
                     const std::string& readBy) {
  const tinygltf::Model& model = source.model();
  source.checkIndex(bufferIndex, model.buffers.size(), element, "buffer");
  const tinygltf::Buffer& buffer = model.buffers[size_t(bufferIndex)];
  const size_t bufferBytes = buffer.data.size();
  if (offset > bufferBytes || size > bufferBytes - offset) {
    // A meshopt fallback buffer may have no data at all (EXT_meshopt_compression, "Fallback buffers").
    for (const char* name : kMeshoptExtensions)
      if (bufferBytes == 0 && extensionObject(buffer.extensions, name))
        source.fail(element, "lies in " + source.bufferName(size_t(bufferIndex)) + ", a " + name +
                                 " fallback buffer without data; read by " + readBy +
                                 "; expected the view to carry the compressed data");
    source.fail(element, "bytes " + std::to_string(offset) + " + " + std::to_string(size) + " are out of range of " +
                             source.bufferName(size_t(bufferIndex)) + ", which has " + std::to_string(bufferBytes) +
                             " bytes; read by " + readBy);
  }
  return {buffer.data.data() + offset, size};
}

// "The bytes of buffer view v": meshopt-compressed views decoded from their compressed source
// (once; the source keeps them), other views the slice of their buffer. `readBy` names the
// reader in messages.
ViewData bufferViewData(const GltfSource& source, int viewIndex, const std::string& readBy) {
  const tinygltf::Model& model = source.model();
  const tinygltf::BufferView& view = model.bufferViews[size_t(viewIndex)];
  const std::string viewName = source.bufferViewName(size_t(viewIndex));
  for (const char* name : kMeshoptExtensions) {
    const tinygltf::Value* extension = extensionObject(view.extensions, name);
    if (!extension) continue;
    auto& decodedViews = source.decoded().views;
    auto it = decodedViews.find(size_t(viewIndex));
    if (it == decodedViews.end()) {
      const std::string element = extensionElement(source, viewName, name);
      const size_t buffer = extensionCount(source, *extension, "buffer", element, true);
      if (buffer > size_t(INT32_MAX)) source.fail(element, "buffer " + std::to_string(buffer) + " does not exist");
      const ViewData compressed =
          bufferSlice(source, int(buffer), extensionCount(source, *extension, "byteOffset", element, false),
                      extensionCount(source, *extension, "byteLength", element, true), element, readBy);
      MeshoptView layout;
      layout.byteStride = extensionCount(source, *extension, "byteStride", element, true);
      layout.count = extensionCount(source, *extension, "count", element, true);
      layout.mode = extensionString(*extension, "mode", "");
      layout.filter = extensionString(*extension, "filter", "NONE");
      if (layout.count != 0 && layout.byteStride > view.byteLength / layout.count)
        source.fail(element, std::to_string(layout.count) + " elements of " + std::to_string(layout.byteStride) +
                                 " bytes do not fit the view's byteLength " + std::to_string(view.byteLength));
      std::vector<unsigned char> decoded;
      const std::string problem = decodeMeshopt(compressed.bytes, compressed.size, layout, decoded);
      if (!problem.empty()) source.fail(element, problem + "; read by " + readBy);
      it = decodedViews.emplace(size_t(viewIndex), std::move(decoded)).first;
    }
    return {it->second.data(), it->second.size()};
  }
  return bufferSlice(source, view.buffer, view.byteOffset, view.byteLength, viewName, readBy);
}

// The first byte of `count` elements of `elementBytes`, `stride` apart, from `offset` into a
// buffer view, after checking that all of them lie inside the view and the view inside its buffer.
const unsigned char* viewBytes(const GltfSource& source, int viewIndex, size_t offset, size_t stride,
                               size_t elementBytes, size_t count, const std::string& accessorName,
                               const std::string& usedAs) {
  const tinygltf::Model& model = source.model();
  source.checkIndex(viewIndex, model.bufferViews.size(), accessorName, "bufferView");
  const std::string viewName = source.bufferViewName(size_t(viewIndex));
  const ViewData view = bufferViewData(source, viewIndex, accessorName + usedAs);
  if (stride < elementBytes)
    source.fail(viewName, "byteStride " + std::to_string(stride) + " is smaller than the " +
                              std::to_string(elementBytes) + "-byte elements of " + accessorName + usedAs);
  // The last byte needed is offset + stride·(count − 1) + elementBytes, compared without overflow.
  const size_t available = view.size;
  const bool fits = offset <= available && elementBytes <= available - offset &&
                    (count - 1) <= (available - offset - elementBytes) / stride;
  if (!fits)
    source.fail(accessorName, std::to_string(count) + " elements of " + std::to_string(elementBytes) +
                                  " bytes (stride " + std::to_string(stride) + ", offset " + std::to_string(offset) +
                                  ") are out of range of " + viewName + ", which has " + std::to_string(available) +
                                  " bytes" + usedAs);
  return view.bytes + offset;
}

void checkAccessorKind(const GltfSource& source, const tinygltf::Accessor& accessor, const std::string& name,
                       const AccessorUse& use, const std::string& usedAs) {
  if (accessor.type != use.type)
    source.fail(name, "has type " + typeName(accessor.type) + usedAs + "; expected " + typeName(use.type));
  const bool allowed = std::find(use.componentTypes.begin(), use.componentTypes.end(), accessor.componentType) !=
                       use.componentTypes.end();
  const bool integer = accessor.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT;
  const bool normalizationWrong = (use.integers == IntegerNormalization::Required && !accessor.normalized) ||
                                  (use.integers == IntegerNormalization::Forbidden && accessor.normalized);
  if (!allowed || (integer && normalizationWrong)) {
    std::string expected;
    for (int t : use.componentTypes) expected += (expected.empty() ? "" : ", ") + componentTypeName(t);
    const char* integers = use.integers == IntegerNormalization::Required    ? " (integers normalized)"
                           : use.integers == IntegerNormalization::Forbidden ? " (integers not normalized)"
                                                                             : "";
    source.fail(name, "has component type " + componentTypeName(accessor.componentType) +
                          (accessor.normalized ? " (normalized)" : "") + usedAs + "; expected " + expected +
                          (use.componentTypes.size() > 1 ? integers : ""));
  }
}

void applySparse(const GltfSource& source, const tinygltf::Accessor& accessor, const std::string& name,
                 const std::string& usedAs, AccessorValues& result) {
  const auto& sparse = accessor.sparse;
  if (sparse.count < 0 || size_t(sparse.count) > accessor.count)
    source.fail(name, "sparse.count " + std::to_string(sparse.count) + " is out of range; the accessor has " +
                          std::to_string(accessor.count) + " elements");
  if (sparse.count == 0) return;
  const int indexType = sparse.indices.componentType;
  if (std::find(kUnsignedIntegers.begin(), kUnsignedIntegers.end(), indexType) == kUnsignedIntegers.end())
    source.fail(name + ".sparse.indices", "has component type " + componentTypeName(indexType) +
                                              "; expected UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
  const size_t count = size_t(sparse.count);
  const size_t indexBytes = componentBytes(indexType);
  const unsigned char* indices = viewBytes(source, sparse.indices.bufferView, size_t(std::max(0, sparse.indices.byteOffset)),
                                           indexBytes, indexBytes, count, name + ".sparse.indices", usedAs);
  const size_t component = componentBytes(accessor.componentType);
  const size_t elementBytes = component * size_t(result.components);
  const unsigned char* values = viewBytes(source, sparse.values.bufferView, size_t(std::max(0, sparse.values.byteOffset)),
                                          elementBytes, elementBytes, count, name + ".sparse.values", usedAs);
  for (size_t k = 0; k < count; ++k) {
    const double target = decodeComponent(indices + k * indexBytes, indexType, false);
    if (target >= double(accessor.count))
      source.fail(name + ".sparse.indices", "index " + std::to_string(size_t(target)) +
                                                " out of range, accessor has " + std::to_string(accessor.count) +
                                                " elements");
    for (int c = 0; c < result.components; ++c)
      result.values[size_t(target) * size_t(result.components) + size_t(c)] =
          decodeComponent(values + k * elementBytes + size_t(c) * component, accessor.componentType, accessor.normalized);
  }
}

int attributeAccessor(const tinygltf::Primitive& primitive, const char* attribute) {
  const auto it = primitive.attributes.find(attribute);
  return it == primitive.attributes.end() ? -1 : it->second;
}

// The corner order of a primitive's triangles, from its (possibly implicit) vertex list.
std::vector<uint32_t> triangleCorners(int mode, const std::vector<uint32_t>& v) {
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

// The two namings have always reported an index past the vertices at different elements (the
// index accessor, or the primitive), and tests and scripts match both wordings.
[[noreturn]] void failIndexOutOfRange(const GltfSource& source, int accessor, const std::string& primitive,
                                      uint64_t index, size_t position, size_t vertexCount) {
  if (source.names() == ElementNames::Words)
    source.fail(source.accessorName(size_t(accessor)),
                "index " + std::to_string(index) + " at position " + std::to_string(position) + " is out of range; " +
                    primitive + " has " + std::to_string(vertexCount) + " vertices");
  source.fail(primitive, "index " + std::to_string(index) + " out of range, accessor has " +
                             std::to_string(vertexCount) + " vertices");
}

// KHR_draco_mesh_compression: the primitive's Draco stream decoded into its accessors' layouts
// and kept by the source, where readAccessor finds it. The accessors give count, type and
// componentType, the stream the values (KHR_draco_mesh_compression, "Overview"); attributes the
// extension does not name are read from their own buffer views, as are the accessors of a file
// whose uncompressed fallback is also present.
void decodeDracoPrimitive(const GltfSource& source, size_t mesh, size_t p, int mode) {
  const tinygltf::Primitive& primitive = source.model().meshes[mesh].primitives[p];
  const tinygltf::Value* extension = extensionObject(primitive.extensions, kDracoExtension);
  if (!extension || source.decoded().dracoPrimitives.count({mesh, p})) return;
  const tinygltf::Model& model = source.model();
  const std::string element = extensionElement(source, source.primitiveName(mesh, p), kDracoExtension);
  if (mode != TINYGLTF_MODE_TRIANGLES)
    source.fail(element, "mode " + std::to_string(mode) + " with Draco compression; expected TRIANGLES (4)");
  if (primitive.indices < 0) source.fail(element, "the primitive has no indices accessor; Draco compression needs one");
  source.checkIndex(primitive.indices, model.accessors.size(), element, "indices accessor");
  const size_t view = extensionCount(source, *extension, "bufferView", element, true);
  source.checkIndex(view > size_t(INT32_MAX) ? -1 : int(view), model.bufferViews.size(), element, "bufferView");
  const ViewData stream = bufferViewData(source, int(view), element);

  std::vector<DracoAttributeRequest> requests;
  std::vector<int> accessors;
  if (extension->Has("attributes") && extension->Get("attributes").IsObject()) {
    const tinygltf::Value& attributes = extension->Get("attributes");
    for (const std::string& attribute : attributes.Keys()) {
      const auto used = primitive.attributes.find(attribute);
      if (used == primitive.attributes.end()) continue;  // decoded data nobody reads
      source.checkIndex(used->second, model.accessors.size(), element, attribute + " accessor");
      const tinygltf::Accessor& accessor = model.accessors[size_t(used->second)];
      const size_t id = extensionCount(source, attributes, attribute.c_str(), element + ".attributes", true);
      if (id > UINT32_MAX) source.fail(element + ".attributes", attribute + " id " + std::to_string(id) + " is too large");
      requests.push_back({uint32_t(id), componentsOf(accessor.type), accessor.componentType});
      accessors.push_back(used->second);
    }
  }
  DracoPrimitive decoded;
  const std::string problem = decodeDraco(stream.bytes, stream.size, requests, decoded);
  if (!problem.empty()) source.fail(element, problem);

  auto& store = source.decoded().accessors;
  for (size_t r = 0; r < requests.size(); ++r) {
    const size_t expected = model.accessors[size_t(accessors[r])].count;
    if (decoded.pointCount != expected)
      source.fail(element, "the Draco stream has " + std::to_string(decoded.pointCount) + " points; " +
                               source.accessorName(size_t(accessors[r])) + " declares " + std::to_string(expected));
    store[size_t(accessors[r])] = std::move(decoded.attributes[r]);
  }
  // The faces as the indices accessor's component type.
  const tinygltf::Accessor& indices = model.accessors[size_t(primitive.indices)];
  const size_t indexBytes = componentBytes(indices.componentType);
  if (indices.type != TINYGLTF_TYPE_SCALAR ||
      std::find(kUnsignedIntegers.begin(), kUnsignedIntegers.end(), indices.componentType) == kUnsignedIntegers.end())
    source.fail(source.accessorName(size_t(primitive.indices)),
                "has type " + typeName(indices.type) + " " + componentTypeName(indices.componentType) +
                    " (indices of " + element + "); expected SCALAR UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
  if (decoded.corners.size() != indices.count)
    source.fail(element, "the Draco stream has " + std::to_string(decoded.corners.size() / 3) + " triangles; " +
                             source.accessorName(size_t(primitive.indices)) + " declares " +
                             std::to_string(indices.count) + " indices");
  const uint64_t largest = indexBytes == 1 ? 0xFFu : indexBytes == 2 ? 0xFFFFu : 0xFFFFFFFFu;
  std::vector<unsigned char> indexData(decoded.corners.size() * indexBytes);
  for (size_t i = 0; i < decoded.corners.size(); ++i) {
    const uint32_t corner = decoded.corners[i];
    if (corner > largest)
      source.fail(element, "Draco index " + std::to_string(corner) + " does not fit the " +
                               componentTypeName(indices.componentType) + " indices accessor");
    if (indexBytes == 1) indexData[i] = uint8_t(corner);
    else if (indexBytes == 2) { const uint16_t v = uint16_t(corner); std::memcpy(&indexData[i * 2], &v, 2); }
    else std::memcpy(&indexData[i * 4], &corner, 4);
  }
  store[size_t(primitive.indices)] = std::move(indexData);
  source.decoded().dracoPrimitives.insert({mesh, p});
}

bool usesExtension(const tinygltf::Model& model, const char* name) {
  return std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), name) != model.extensionsUsed.end();
}

}  // namespace

GltfSource::GltfSource(const tinygltf::Model& model, std::string path, ElementNames names, std::string suffix)
    : model_(model),
      path_(std::move(path)),
      names_(names),
      suffix_(std::move(suffix)),
      decoded_(std::make_shared<Decoded>()) {}

void GltfSource::fail(const std::string& element, const std::string& problem) const {
  throw InputError({path_, 0, 0, element}, problem + suffix_);
}

void GltfSource::checkIndex(int index, size_t size, const std::string& user, const std::string& what) const {
  if (index < 0 || size_t(index) >= size)
    fail(user, what + " " + std::to_string(index) + " does not exist; expected an index below " + std::to_string(size));
}

std::string GltfSource::accessorName(size_t index) const {
  return names_ == ElementNames::Words ? "accessor " + std::to_string(index) : indexed("accessors", index);
}

std::string GltfSource::bufferViewName(size_t index) const {
  return names_ == ElementNames::Words ? "buffer view " + std::to_string(index) : indexed("bufferViews", index);
}

std::string GltfSource::bufferName(size_t index) const {
  return names_ == ElementNames::Words ? "buffer " + std::to_string(index) : indexed("buffers", index);
}

std::string GltfSource::primitiveName(size_t mesh, size_t primitive) const {
  if (names_ == ElementNames::JsonPaths) return indexed(indexed("meshes", mesh) + ".primitives", primitive);
  std::string name = "mesh " + std::to_string(mesh);
  if (!model_.meshes[mesh].name.empty()) name += " ('" + model_.meshes[mesh].name + "')";
  return name + " primitive " + std::to_string(primitive);
}

void checkRequiredExtensions(const GltfSource& source, const std::vector<std::string>& implemented) {
  for (const std::string& extension : source.model().extensionsRequired)
    if (std::find(implemented.begin(), implemented.end(), extension) == implemented.end()) {
      std::string list;
      for (const std::string& name : implemented) list += (list.empty() ? "\"" : ", \"") + name + "\"";
      source.fail("extensionsRequired", "the file requires extension " + extension +
                                            ", which geri does not implement; geri implements " + list);
    }
}

std::vector<std::string> unimplementedExtensions(const tinygltf::Model& model,
                                                 const std::vector<std::string>& implemented) {
  std::vector<std::string> missing;
  for (const std::string& extension : model.extensionsUsed)
    if (std::find(implemented.begin(), implemented.end(), extension) == implemented.end()) missing.push_back(extension);
  return missing;
}

AccessorValues readAccessor(const GltfSource& source, int index, const AccessorUse& use) {
  const tinygltf::Model& model = source.model();
  source.checkIndex(index, model.accessors.size(), use.user, use.role + " accessor");
  const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
  const std::string name = source.accessorName(size_t(index));
  const std::string usedAs = " (" + use.role + " of " + use.user + ")";
  checkAccessorKind(source, accessor, name, use, usedAs);

  AccessorValues result;
  result.count = accessor.count;
  result.components = componentsOf(accessor.type);
  if (accessor.count == 0) return result;
  const size_t component = componentBytes(accessor.componentType);
  const size_t elementBytes = component * size_t(result.components);

  if (const auto draco = source.decoded().accessors.find(size_t(index)); draco != source.decoded().accessors.end()) {
    // Decoded by readPrimitive in the accessor's own layout, one element per vertex or index.
    if (draco->second.size() != accessor.count * elementBytes)
      source.fail(name, "count " + std::to_string(accessor.count) + " does not match the " +
                            std::to_string(draco->second.size() / elementBytes) + " elements of its Draco stream" +
                            usedAs);
    result.values.assign(accessor.count * size_t(result.components), 0.0);
    for (size_t e = 0; e < accessor.count; ++e)
      for (int c = 0; c < result.components; ++c)
        result.values[e * size_t(result.components) + size_t(c)] = decodeComponent(
            draco->second.data() + e * elementBytes + size_t(c) * component, accessor.componentType, accessor.normalized);
  } else if (accessor.bufferView >= 0) {
    source.checkIndex(accessor.bufferView, model.bufferViews.size(), name, "bufferView");
    const size_t viewStride = model.bufferViews[size_t(accessor.bufferView)].byteStride;
    const size_t stride = viewStride != 0 ? viewStride : elementBytes;
    // Checked before anything is allocated, so a count the buffer cannot back costs nothing.
    const unsigned char* data =
        viewBytes(source, accessor.bufferView, accessor.byteOffset, stride, elementBytes, accessor.count, name, usedAs);
    result.values.assign(accessor.count * size_t(result.components), 0.0);
    for (size_t e = 0; e < accessor.count; ++e)
      for (int c = 0; c < result.components; ++c)
        result.values[e * size_t(result.components) + size_t(c)] =
            decodeComponent(data + e * stride + size_t(c) * component, accessor.componentType, accessor.normalized);
  } else if (!accessor.sparse.isSparse) {
    source.fail(name, "has neither a bufferView nor sparse values" + usedAs);
  } else {
    if (accessor.count > kMaxZeroAccessorElements)
      source.fail(name, "count " + std::to_string(accessor.count) + " is more than the " +
                            std::to_string(kMaxZeroAccessorElements) + " elements geri accepts without a bufferView" +
                            usedAs);
    result.values.assign(accessor.count * size_t(result.components), 0.0);
  }
  if (accessor.sparse.isSparse) applySparse(source, accessor, name, usedAs, result);
  for (size_t i = 0; i < result.values.size(); ++i)
    if (!std::isfinite(result.values[i]))
      source.fail(name, use.elementNoun + " " + std::to_string(i / size_t(result.components)) +
                            " holds a value that is NaN or infinite" + usedAs + "; expected finite numbers");
  return result;
}

int primitiveMode(const GltfSource& source, size_t mesh, size_t primitive) {
  const int mode = source.model().meshes[mesh].primitives[primitive].mode;
  const int resolved = mode == -1 ? TINYGLTF_MODE_TRIANGLES : mode;
  if (resolved < TINYGLTF_MODE_POINTS || resolved > TINYGLTF_MODE_TRIANGLE_FAN)
    source.fail(source.primitiveName(mesh, primitive),
                "mode " + std::to_string(resolved) + " is not a glTF primitive mode (0 to 6)");
  return resolved;
}

bool isTriangleMode(int mode) {
  return mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN;
}

PrimitiveGeometry readPrimitive(const GltfSource& source, size_t mesh, size_t p, int texcoordSet) {
  const tinygltf::Primitive& primitive = source.model().meshes[mesh].primitives[p];
  const std::string name = source.primitiveName(mesh, p);
  const int mode = primitiveMode(source, mesh, p);
  if (!isTriangleMode(mode))
    source.fail(name, "mode " + std::to_string(mode) + " (points or lines) is not read; expected triangles");

  decodeDracoPrimitive(source, mesh, p, mode);

  const int positionIndex = attributeAccessor(primitive, "POSITION");
  if (positionIndex < 0) source.fail(name, "has no POSITION attribute");
  const std::vector<int> floats{TINYGLTF_COMPONENT_TYPE_FLOAT};
  // KHR_mesh_quantization's table ("Extending Mesh Attributes"): integer positions (normalized or
  // not), normalized signed normals, integer texture coordinates (normalized or not).
  const bool quantized = usesExtension(source.model(), "KHR_mesh_quantization");
  const std::vector<int> allIntegers{TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
  const AccessorUse positionUse =
      quantized ? AccessorUse{name, "POSITION", TINYGLTF_TYPE_VEC3, allIntegers, IntegerNormalization::Either, "vertex"}
                : AccessorUse{name, "POSITION", TINYGLTF_TYPE_VEC3, floats, IntegerNormalization::Forbidden, "vertex"};
  const AccessorValues positions = readAccessor(source, positionIndex, positionUse);
  PrimitiveGeometry geometry;
  geometry.positions.reserve(positions.count);
  for (size_t v = 0; v < positions.count; ++v)
    geometry.positions.push_back(Vec3f(float(positions.at(v, 0)), float(positions.at(v, 1)), float(positions.at(v, 2))));

  const auto sameCount = [&](const AccessorValues& a, const char* role) {
    if (a.count != positions.count)
      source.fail(name, std::string(role) + " has " + std::to_string(a.count) + " elements; expected one per vertex (" +
                            std::to_string(positions.count) + ")");
  };
  if (const int normalIndex = attributeAccessor(primitive, "NORMAL"); normalIndex >= 0) {
    const AccessorUse normalUse =
        quantized ? AccessorUse{name, "NORMAL", TINYGLTF_TYPE_VEC3,
                                {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT},
                                IntegerNormalization::Required, "vertex"}
                  : AccessorUse{name, "NORMAL", TINYGLTF_TYPE_VEC3, floats, IntegerNormalization::Forbidden, "vertex"};
    const AccessorValues normals = readAccessor(source, normalIndex, normalUse);
    sameCount(normals, "NORMAL");
    geometry.hasNormals = true;
    geometry.normals.reserve(normals.count);
    for (size_t v = 0; v < normals.count; ++v)
      geometry.normals.push_back(Vec3f(float(normals.at(v, 0)), float(normals.at(v, 1)), float(normals.at(v, 2))));
  }
  const std::string texcoords = "TEXCOORD_" + std::to_string(texcoordSet);
  if (const int uvIndex = attributeAccessor(primitive, texcoords.c_str()); uvIndex >= 0) {
    geometry.texcoords = readAccessor(
        source, uvIndex,
        quantized ? AccessorUse{name, texcoords, TINYGLTF_TYPE_VEC2, allIntegers, IntegerNormalization::Either, "vertex"}
                  : AccessorUse{name, texcoords, TINYGLTF_TYPE_VEC2,
                                {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                                IntegerNormalization::Required, "vertex"});
    sameCount(geometry.texcoords, texcoords.c_str());
    geometry.hasTexcoords = true;
  }
  if (const int colorIndex = attributeAccessor(primitive, "COLOR_0"); colorIndex >= 0) {
    // COLOR_0 is VEC3 or VEC4 (glTF 2.0, 3.7.2.1); the accessor's own type picks which is checked.
    const auto& accessors = source.model().accessors;
    const bool rgba = size_t(colorIndex) < accessors.size() && accessors[size_t(colorIndex)].type == TINYGLTF_TYPE_VEC4;
    const AccessorValues colors = readAccessor(
        source, colorIndex,
        {name, "COLOR_0", rgba ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
         {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
         IntegerNormalization::Required, "vertex"});
    sameCount(colors, "COLOR_0");
    geometry.hasColors = true;
    geometry.colorAlphaDropped = rgba;
    geometry.colors.reserve(colors.count);
    for (size_t v = 0; v < colors.count; ++v)
      geometry.colors.push_back(Vec3f(float(colors.at(v, 0)), float(colors.at(v, 1)), float(colors.at(v, 2))));
  }

  std::vector<uint32_t> vertices;
  if (primitive.indices < 0) {
    vertices.reserve(positions.count);
    for (size_t v = 0; v < positions.count; ++v) vertices.push_back(uint32_t(v));
  } else {
    const AccessorValues indices =
        readAccessor(source, primitive.indices,
                     {name, "indices", TINYGLTF_TYPE_SCALAR, kUnsignedIntegers, IntegerNormalization::Either, "element"});
    vertices.reserve(indices.count);
    for (size_t i = 0; i < indices.count; ++i) {
      const double index = indices.values[i];
      if (index >= double(positions.count))
        failIndexOutOfRange(source, primitive.indices, name, uint64_t(index), i, positions.count);
      vertices.push_back(uint32_t(index));
    }
  }
  geometry.corners = triangleCorners(mode, vertices);
  return geometry;
}

}  // namespace geri::gltf
