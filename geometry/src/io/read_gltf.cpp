// glTF 2.0 (.gltf and .glb) through tinygltf: the default scene's node tree (or every root node
// when there is no default scene) is flattened into one PolygonMesh of triangles in world space.
// tinygltf parses the JSON and the buffers but does not check that accessors stay inside their
// buffer views and buffers, nor that indices stay inside the vertex arrays: that is done here,
// before any byte is read through an accessor.
#include "readers.h"

#include "geri/core/transform.h"
#include "geri/geometry/gltf_layout.h"

// Debian ships tinygltf as a shared library with the implementation (and its stb/json
// dependencies) compiled in, so only the declarations are needed here.
#include <tiny_gltf.h>

#include <array>
#include <cmath>
#include <cstring>
#include <exception>
#include <initializer_list>
#include <new>
#include <string>
#include <utility>
#include <vector>

namespace geri::meshio {

namespace {

using gltf::componentBytes;
using gltf::componentsOf;
using gltf::componentTypeName;
using gltf::typeName;

std::string accessorName(int index) { return "accessor " + std::to_string(index); }

std::string primitiveName(const tinygltf::Model& model, size_t mesh, size_t primitive) {
  std::string name = "mesh " + std::to_string(mesh);
  if (!model.meshes[mesh].name.empty()) name += " ('" + model.meshes[mesh].name + "')";
  return name + " primitive " + std::to_string(primitive);
}

// An accessor whose every element has been checked to lie inside its buffer.
struct CheckedAccessor {
  const unsigned char* data = nullptr;
  size_t stride = 0;
  size_t count = 0;
  int componentType = 0;

  template <class T>
  T component(size_t element, int component) const {
    T value;
    std::memcpy(&value, data + element * stride + size_t(component) * sizeof(T), sizeof value);
    return value;
  }
};

class GltfFlattener {
 public:
  GltfFlattener(const tinygltf::Model& model, const std::string& path) : model_(model), path_(path) {}

  PolygonMesh flatten() {
    readMaterials();
    for (int root : rootNodes()) visitTree(root);
    finishAttributes();
    return std::move(mesh_);
  }

 private:
  [[noreturn]] void failAt(const std::string& element, const std::string& problem) const {
    fail(path_, 0, element, problem);
  }

  void readMaterials() {
    for (size_t m = 0; m < model_.materials.size(); ++m) {
      const tinygltf::Material& source = model_.materials[m];
      MeshMaterial material;
      material.name = source.name;
      const auto& base = source.pbrMetallicRoughness.baseColorFactor;
      if (base.size() >= 3) material.kd = Vec3f(float(base[0]), float(base[1]), float(base[2]));
      if (source.emissiveFactor.size() >= 3)
        material.emission =
            Vec3f(float(source.emissiveFactor[0]), float(source.emissiveFactor[1]), float(source.emissiveFactor[2]));
      if (!isFinite(material.kd) || !isFinite(material.emission))
        failAt("material " + std::to_string(m), "baseColorFactor or emissiveFactor is not finite; expected numbers");
      mesh_.materials.push_back(std::move(material));
    }
  }

  std::vector<int> rootNodes() const {
    std::vector<int> roots;
    if (model_.defaultScene >= 0) {
      if (size_t(model_.defaultScene) >= model_.scenes.size())
        failAt("scene", "default scene " + std::to_string(model_.defaultScene) + " does not exist; the file has " +
                            std::to_string(model_.scenes.size()) + " scenes");
      roots = model_.scenes[size_t(model_.defaultScene)].nodes;
    } else {
      // Without a default scene every node that is nobody's child is drawn.
      std::vector<char> isChild(model_.nodes.size(), 0);
      for (const auto& node : model_.nodes)
        for (int child : node.children)
          if (child >= 0 && size_t(child) < model_.nodes.size()) isChild[size_t(child)] = 1;
      for (size_t n = 0; n < model_.nodes.size(); ++n)
        if (!isChild[n]) roots.push_back(int(n));
    }
    for (int node : roots)
      if (node < 0 || size_t(node) >= model_.nodes.size())
        failAt("scene", "root node " + std::to_string(node) + " does not exist; the file has " +
                            std::to_string(model_.nodes.size()) + " nodes");
    return roots;
  }

  Transform localTransform(int nodeIndex) const {
    const tinygltf::Node& node = model_.nodes[size_t(nodeIndex)];
    const std::string name = "node " + std::to_string(nodeIndex);
    const auto requireFinite = [&](const std::vector<double>& values, size_t expected, const char* what) {
      if (values.size() != expected)
        failAt(name, std::string(what) + " has " + std::to_string(values.size()) + " numbers; expected " +
                         std::to_string(expected));
      for (double v : values)
        if (!std::isfinite(v)) failAt(name, std::string(what) + " is not finite; expected finite numbers");
    };
    if (!node.matrix.empty()) {
      requireFinite(node.matrix, 16, "matrix");
      std::array<double, 16> rowMajor;
      for (int row = 0; row < 4; ++row)
        for (int column = 0; column < 4; ++column) rowMajor[size_t(row * 4 + column)] = node.matrix[size_t(column * 4 + row)];
      return Transform(rowMajor);
    }
    Transform t;
    if (!node.translation.empty()) {
      requireFinite(node.translation, 3, "translation");
      t = Transform::translate(Vec3f(float(node.translation[0]), float(node.translation[1]), float(node.translation[2])));
    }
    if (!node.rotation.empty()) {
      requireFinite(node.rotation, 4, "rotation");
      const auto& q = node.rotation;  // glTF order: x, y, z, w
      if (q[0] == 0 && q[1] == 0 && q[2] == 0 && q[3] == 0)
        failAt(name, "rotation is the zero quaternion; expected a unit quaternion (x, y, z, w)");
      t = t * Transform::rotateQuaternion(q[3], q[0], q[1], q[2]);
    }
    if (!node.scale.empty()) {
      requireFinite(node.scale, 3, "scale");
      t = t * Transform::scale(Vec3f(float(node.scale[0]), float(node.scale[1]), float(node.scale[2])));
    }
    return t;
  }

  // Iterative, so that a deep (hostile) hierarchy cannot overflow the stack; each node may be
  // entered once, which also rules out cycles and the exponential blow-up of shared subtrees.
  void visitTree(int root) {
    std::vector<std::pair<int, Transform>> pending{{root, Transform()}};
    if (visited_.empty()) visited_.assign(model_.nodes.size(), 0);
    while (!pending.empty()) {
      auto [nodeIndex, parentFromNode] = std::move(pending.back());
      pending.pop_back();
      if (visited_[size_t(nodeIndex)])
        failAt("node " + std::to_string(nodeIndex),
               "node is reached twice (it has two parents, is its own ancestor or is listed twice); expected the "
               "nodes to form trees");
      visited_[size_t(nodeIndex)] = 1;
      const Transform worldFromNode = parentFromNode * localTransform(nodeIndex);
      const tinygltf::Node& node = model_.nodes[size_t(nodeIndex)];
      if (node.mesh >= 0) {
        if (size_t(node.mesh) >= model_.meshes.size())
          failAt("node " + std::to_string(nodeIndex), "mesh " + std::to_string(node.mesh) +
                                                          " does not exist; the file has " +
                                                          std::to_string(model_.meshes.size()) + " meshes");
        const auto& primitives = model_.meshes[size_t(node.mesh)].primitives;
        for (size_t p = 0; p < primitives.size(); ++p) appendPrimitive(size_t(node.mesh), p, worldFromNode);
      } else if (node.mesh < -1) {
        failAt("node " + std::to_string(nodeIndex), "mesh index " + std::to_string(node.mesh) + " is negative");
      }
      // Pushed in reverse so that children come out in file order.
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) {
        const int child = *it;
        if (child < 0 || size_t(child) >= model_.nodes.size())
          failAt("node " + std::to_string(nodeIndex), "child " + std::to_string(child) +
                                                          " does not exist; the file has " +
                                                          std::to_string(model_.nodes.size()) + " nodes");
        pending.emplace_back(child, worldFromNode);
      }
    }
  }

  CheckedAccessor checkAccessor(int index, const std::string& user, const char* role, int expectedType,
                                std::initializer_list<int> componentTypes, bool mustBeNormalized = false) const {
    if (index < 0 || size_t(index) >= model_.accessors.size())
      failAt(user, std::string(role) + " accessor " + std::to_string(index) + " does not exist; the file has " +
                       std::to_string(model_.accessors.size()) + " accessors");
    const tinygltf::Accessor& accessor = model_.accessors[size_t(index)];
    const std::string name = accessorName(index);
    const std::string usedAs = " (" + std::string(role) + " of " + user + ")";
    if (accessor.sparse.isSparse)
      failAt(name, "sparse accessors are not supported" + usedAs + "; expected plain accessor data");
    if (accessor.type != expectedType)
      failAt(name, std::string("has type ") + typeName(accessor.type) + usedAs + "; expected " + typeName(expectedType));
    bool typeOk = false;
    for (int t : componentTypes) typeOk |= accessor.componentType == t;
    if (!typeOk || (mustBeNormalized && accessor.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !accessor.normalized)) {
      std::string allowed;
      for (int t : componentTypes) allowed += std::string(allowed.empty() ? "" : ", ") + componentTypeName(t);
      failAt(name, std::string("has component type ") + componentTypeName(accessor.componentType) +
                       (accessor.normalized ? " (normalized)" : "") + usedAs + "; expected " + allowed +
                       (mustBeNormalized ? " (integers normalized)" : ""));
    }

    CheckedAccessor checked;
    checked.count = accessor.count;
    checked.componentType = accessor.componentType;
    if (accessor.count == 0) return checked;
    if (accessor.bufferView < 0 || size_t(accessor.bufferView) >= model_.bufferViews.size())
      failAt(name, "buffer view " + std::to_string(accessor.bufferView) + " does not exist" + usedAs +
                       "; expected an accessor backed by a buffer view (all-zero accessors are not supported)");
    const tinygltf::BufferView& view = model_.bufferViews[size_t(accessor.bufferView)];
    const std::string viewName = "buffer view " + std::to_string(accessor.bufferView);
    if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size())
      failAt(name, viewName + " refers to buffer " + std::to_string(view.buffer) + ", which does not exist");
    const size_t bufferBytes = model_.buffers[size_t(view.buffer)].data.size();
    if (view.byteOffset > bufferBytes || view.byteLength > bufferBytes - view.byteOffset)
      failAt(name, viewName + " (bytes " + std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
                       ") is out of range of buffer " + std::to_string(view.buffer) + " (" +
                       std::to_string(bufferBytes) + " bytes)");
    const size_t elementBytes = componentBytes(accessor.componentType) * size_t(componentsOf(accessor.type));
    const size_t stride = view.byteStride != 0 ? view.byteStride : elementBytes;
    if (stride < elementBytes)
      failAt(name, viewName + " has byteStride " + std::to_string(stride) + ", smaller than the " +
                       std::to_string(elementBytes) + "-byte elements; expected at least the element size");
    // Last byte needed: byteOffset + stride * (count - 1) + elementBytes, computed without overflow.
    const size_t available = view.byteLength;
    const bool fits = accessor.byteOffset <= available && elementBytes <= available - accessor.byteOffset &&
                      (accessor.count - 1) <= (available - accessor.byteOffset - elementBytes) / stride;
    if (!fits)
      failAt(name, std::to_string(accessor.count) + " elements of " + std::to_string(elementBytes) +
                       " bytes (stride " + std::to_string(stride) + ", offset " + std::to_string(accessor.byteOffset) +
                       ") are out of range of " + viewName + " (" + std::to_string(available) + " bytes)" + usedAs);
    checked.data = model_.buffers[size_t(view.buffer)].data.data() + view.byteOffset + accessor.byteOffset;
    checked.stride = stride;
    return checked;
  }

  void appendPrimitive(size_t meshIndex, size_t primitiveIndex, const Transform& worldFromMesh) {
    const tinygltf::Primitive& primitive = model_.meshes[meshIndex].primitives[primitiveIndex];
    const std::string name = primitiveName(model_, meshIndex, primitiveIndex);
    if (primitive.mode != -1 && primitive.mode != TINYGLTF_MODE_TRIANGLES)
      failAt(name, "mode " + std::to_string(primitive.mode) +
                       " (points, lines, strips or fans) is not supported; expected triangles (mode 4)");
    const auto attribute = [&](const char* key) {
      const auto it = primitive.attributes.find(key);
      return it == primitive.attributes.end() ? -1 : it->second;
    };
    const int positionIndex = attribute("POSITION");
    if (positionIndex < 0) failAt(name, "has no POSITION attribute; expected one");
    const CheckedAccessor positions =
        checkAccessor(positionIndex, name, "POSITION", TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT});

    const auto sameCount = [&](const CheckedAccessor& a, int index, const char* role) {
      if (a.count != positions.count)
        failAt(accessorName(index), std::string(role) + " of " + name + " has " + std::to_string(a.count) +
                                        " elements; expected one per vertex (" + std::to_string(positions.count) + ")");
    };
    const int normalIndex = attribute("NORMAL");
    CheckedAccessor normals;
    if (normalIndex >= 0) {
      normals = checkAccessor(normalIndex, name, "NORMAL", TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT});
      sameCount(normals, normalIndex, "NORMAL");
    }
    const int uvIndex = attribute("TEXCOORD_0");
    CheckedAccessor uvs;
    if (uvIndex >= 0) {
      uvs = checkAccessor(uvIndex, name, "TEXCOORD_0", TINYGLTF_TYPE_VEC2,
                          {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                          true);
      sameCount(uvs, uvIndex, "TEXCOORD_0");
    }
    if (primitive.material < -1 || primitive.material >= int(model_.materials.size()))
      failAt(name, "material " + std::to_string(primitive.material) + " does not exist; the file has " +
                       std::to_string(model_.materials.size()) + " materials");

    const size_t base = mesh_.positions.size();
    if (positions.count > UINT32_MAX - base)
      failAt(name, "the scene has more than 2^32 - 1 vertices in total; at most that many are supported");

    // Normals go through the inverse transpose; a singular transform has none, and such a
    // primitive is flat anyway, so it is treated as having no normals.
    const bool useNormals = normalIndex >= 0 && worldFromMesh.isInvertible();
    for (size_t v = 0; v < positions.count; ++v) {
      const Vec3f p(positions.component<float>(v, 0), positions.component<float>(v, 1),
                    positions.component<float>(v, 2));
      mesh_.positions.push_back(worldFromMesh.applyToPoint(p));
      Vec3f n(0.0f);
      if (useNormals) {
        n = worldFromMesh.applyToNormal(
            Vec3f(normals.component<float>(v, 0), normals.component<float>(v, 1), normals.component<float>(v, 2)));
        const float len = length(n);
        if (len > 0.0f) n = n / len;  // zero normals in the file stay zero rather than become NaN
      }
      normalValues_.push_back(n);
      vertexHasNormal_.push_back(useNormals ? 1 : 0);
      // glTF puts the texture origin at the top left; geri, like OBJ, at the bottom left.
      if (uvIndex >= 0) {
        const Vec2f uv = readUv(uvs, v);
        uvValues_.push_back(Vec2f(uv.x, 1.0f - uv.y));
      } else {
        uvValues_.push_back(Vec2f(0.0f, 0.0f));
      }
    }
    anyNormals_ |= useNormals;
    anyUvs_ |= uvIndex >= 0;

    // glTF's winding is counter-clockwise in the node's frame; a mirroring transform turns it
    // clockwise in the world, so the triangle is reversed to keep its front face outward.
    const bool mirrored = worldFromMesh.determinant3x3() < 0;
    const auto appendTriangle = [&](uint32_t a, uint32_t b, uint32_t c) {
      mesh_.faceSizes.push_back(3);
      mesh_.faceIndices.push_back(uint32_t(base) + a);
      mesh_.faceIndices.push_back(uint32_t(base) + (mirrored ? c : b));
      mesh_.faceIndices.push_back(uint32_t(base) + (mirrored ? b : c));
      if (!model_.materials.empty()) mesh_.faceMaterials.push_back(primitive.material);
    };
    if (primitive.indices >= 0) {
      const CheckedAccessor indices =
          checkAccessor(primitive.indices, name, "indices", TINYGLTF_TYPE_SCALAR,
                        {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                         TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
      if (indices.count % 3 != 0)
        failAt(accessorName(primitive.indices), "index count " + std::to_string(indices.count) + " of " + name +
                                                    " is not a multiple of 3; expected whole triangles");
      uint32_t corner[3];
      for (size_t i = 0; i < indices.count; ++i) {
        const uint32_t index = readIndex(indices, i);
        if (index >= positions.count)
          failAt(accessorName(primitive.indices),
                 "index " + std::to_string(index) + " at position " + std::to_string(i) + " is out of range; " + name +
                     " has " + std::to_string(positions.count) + " vertices");
        corner[i % 3] = index;
        if (i % 3 == 2) appendTriangle(corner[0], corner[1], corner[2]);
      }
    } else {
      if (positions.count % 3 != 0)
        failAt(name, "is not indexed and has " + std::to_string(positions.count) +
                         " vertices, not a multiple of 3; expected whole triangles");
      for (size_t v = 0; v + 2 < positions.count; v += 3) appendTriangle(uint32_t(v), uint32_t(v + 1), uint32_t(v + 2));
    }
  }

  static Vec2f readUv(const CheckedAccessor& uvs, size_t v) {
    switch (uvs.componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return Vec2f(uvs.component<uint8_t>(v, 0) / 255.0f, uvs.component<uint8_t>(v, 1) / 255.0f);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return Vec2f(uvs.component<uint16_t>(v, 0) / 65535.0f, uvs.component<uint16_t>(v, 1) / 65535.0f);
      default:
        return Vec2f(uvs.component<float>(v, 0), uvs.component<float>(v, 1));
    }
  }

  static uint32_t readIndex(const CheckedAccessor& indices, size_t i) {
    switch (indices.componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return indices.component<uint8_t>(i, 0);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return indices.component<uint16_t>(i, 0);
      default: return indices.component<uint32_t>(i, 0);
    }
  }

  // Normals and uvs are per vertex. Primitives that lack them (while others have them) get
  // area-weighted normals from their own triangles and zero uvs, so the merged mesh stays uniform.
  void finishAttributes() {
    if (anyNormals_) {
      for (size_t corner = 0; corner + 2 < mesh_.faceIndices.size(); corner += 3) {
        const uint32_t a = mesh_.faceIndices[corner], b = mesh_.faceIndices[corner + 1], c = mesh_.faceIndices[corner + 2];
        if (vertexHasNormal_[a]) continue;  // a primitive has normals for all its vertices or none
        const Vec3f areaNormal =
            cross(mesh_.positions[b] - mesh_.positions[a], mesh_.positions[c] - mesh_.positions[a]);
        normalValues_[a] += areaNormal;
        normalValues_[b] += areaNormal;
        normalValues_[c] += areaNormal;
      }
      for (size_t v = 0; v < normalValues_.size(); ++v) {
        if (vertexHasNormal_[v]) continue;
        const float len = length(normalValues_[v]);
        normalValues_[v] = len > 0.0f && std::isfinite(len) ? normalValues_[v] / len : Vec3f(0.0f, 0.0f, 1.0f);
      }
      mesh_.normals.values = std::move(normalValues_);
    }
    if (anyUvs_) mesh_.uvs.values = std::move(uvValues_);
  }

  const tinygltf::Model& model_;
  const std::string& path_;
  PolygonMesh mesh_;
  std::vector<char> visited_;
  std::vector<Vec3f> normalValues_;
  std::vector<char> vertexHasNormal_;
  std::vector<Vec2f> uvValues_;
  bool anyNormals_ = false;
  bool anyUvs_ = false;
};

// Textures are of no use to the mesh, and decoding them would only cost time and expose the
// image decoders to the input.
bool ignoreImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

}  // namespace

PolygonMesh readGltf(const std::string& path, bool binary) {
  const std::string problem = gltf::containerProblem(path, binary);
  if (!problem.empty()) fail(path, 0, "", problem);
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&ignoreImage, nullptr);
  tinygltf::Model model;
  std::string errors, warnings;
  bool ok = false;
  try {
    ok = binary ? loader.LoadBinaryFromFile(&model, &errors, &warnings, path)
                : loader.LoadASCIIFromFile(&model, &errors, &warnings, path);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    // tinygltf reports through `errors`, but its JSON library may still throw on odd input.
    errors = e.what();
    ok = false;
  }
  while (!errors.empty() && (errors.back() == '\n' || errors.back() == ' ')) errors.pop_back();
  if (!ok || !errors.empty())
    fail(path, 0, "", (errors.empty() ? std::string("tinygltf could not load the file") : errors) +
                          (binary ? "; expected a valid glTF 2.0 binary (.glb)" : "; expected valid glTF 2.0 JSON"));

  // These change how vertex data is stored; without them the accessors would be misread.
  for (const std::string& extension : model.extensionsRequired)
    if (extension == "KHR_draco_mesh_compression" || extension == "EXT_meshopt_compression" ||
        extension == "KHR_mesh_quantization")
      fail(path, 0, "extensionsRequired",
           "required extension " + extension + " is not supported; expected uncompressed, float vertex data");

  return GltfFlattener(model, path).flatten();
}

}  // namespace geri::meshio
