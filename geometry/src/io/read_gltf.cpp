// glTF 2.0 (.gltf and .glb) through tinygltf: the default scene's node tree (or every root node
// when there is no default scene) is flattened into one PolygonMesh of triangles in world space.
// Accessors and primitives are read by the checked reader scene includes use too
// (geri/geometry/gltf_primitive.h); this file walks the nodes and merges the primitives.
#include "readers.h"

#include "geri/core/transform.h"
#include "geri/geometry/gltf_layout.h"
#include "geri/geometry/gltf_primitive.h"

// Debian ships tinygltf as a shared library with the implementation (and its stb/json
// dependencies) compiled in, so only the declarations are needed here.
#include <tiny_gltf.h>

#include <array>
#include <cmath>
#include <exception>
#include <new>
#include <string>
#include <utility>
#include <vector>

namespace geri::meshio {

namespace {

constexpr const char* kTextureTransform = "KHR_texture_transform";

// KHR_texture_transform on a material's base colour texture, applied to (s, t) in the file's
// texture space as the extension's matrix T · R · S: gltfpack stores quantized texture
// coordinates and undoes the quantization with it, so without it the uvs would be wrong.
struct TextureTransform {
  bool present = false;
  double offset[2] = {0, 0}, rotation = 0, scale[2] = {1, 1};
  int texCoord = 0;

  void apply(double& s, double& t) const {
    const double x = scale[0] * s, y = scale[1] * t;
    const double c = std::cos(rotation), n = std::sin(rotation);
    s = c * x - n * y + offset[0];  // the extension's GLSL rotation matrix, columns (cos, sin), (−sin, cos)
    t = n * x + c * y + offset[1];
  }
};

class GltfFlattener {
 public:
  GltfFlattener(const tinygltf::Model& model, const std::string& path)
      : model_(model), path_(path), source_(model, path, gltf::ElementNames::Words) {}

  const gltf::GltfSource& source() const { return source_; }

  PolygonMesh flatten() {
    readMaterials();
    for (int root : rootNodes()) visitTree(root);
    finishAttributes();
    return std::move(mesh_);
  }
  // Whether a COLOR_0 had an alpha component, which geri does not use.
  bool colorAlphaDropped() const { return colorAlphaDropped_; }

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
      textureTransforms_.push_back(baseColorTransform(m));
    }
  }

  TextureTransform baseColorTransform(size_t m) const {
    TextureTransform transform;
    const tinygltf::TextureInfo& texture = model_.materials[m].pbrMetallicRoughness.baseColorTexture;
    const auto it = texture.extensions.find(kTextureTransform);
    if (it == texture.extensions.end() || !it->second.IsObject()) return transform;
    const tinygltf::Value& v = it->second;
    const std::string element = "material " + std::to_string(m) + " baseColorTexture " + kTextureTransform;
    const auto number = [&](const tinygltf::Value& x, const char* what) {
      if (!x.IsNumber() || !std::isfinite(x.GetNumberAsDouble()))
        failAt(element, std::string(what) + " is not a finite number");
      return x.GetNumberAsDouble();
    };
    const auto pair = [&](const char* key, double* out) {
      if (!v.Has(key)) return;
      const tinygltf::Value& a = v.Get(key);
      if (!a.IsArray() || a.ArrayLen() != 2) failAt(element, std::string(key) + " is not an array of 2 numbers");
      out[0] = number(a.Get(0), key);
      out[1] = number(a.Get(1), key);
    };
    transform.present = true;
    pair("offset", transform.offset);
    pair("scale", transform.scale);
    if (v.Has("rotation")) transform.rotation = number(v.Get("rotation"), "rotation");
    transform.texCoord = texture.texCoord;
    if (v.Has("texCoord")) transform.texCoord = int(number(v.Get("texCoord"), "texCoord"));
    return transform;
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

  void appendPrimitive(size_t meshIndex, size_t primitiveIndex, const Transform& worldFromMesh) {
    const tinygltf::Primitive& primitive = model_.meshes[meshIndex].primitives[primitiveIndex];
    const std::string name = source_.primitiveName(meshIndex, primitiveIndex);
    const int mode = gltf::primitiveMode(source_, meshIndex, primitiveIndex);
    // A mesh file has no place for a warning, so what a scene include skips is refused here.
    if (!gltf::isTriangleMode(mode))
      failAt(name, "mode " + std::to_string(mode) +
                       " (points or lines) is not supported; expected triangles, a triangle strip or a triangle fan "
                       "(mode 4, 5 or 6)");
    const gltf::PrimitiveGeometry geometry = gltf::readPrimitive(source_, meshIndex, primitiveIndex);
    if (primitive.material < -1 || primitive.material >= int(model_.materials.size()))
      failAt(name, "material " + std::to_string(primitive.material) + " does not exist; the file has " +
                       std::to_string(model_.materials.size()) + " materials");

    const size_t base = mesh_.positions.size();
    const size_t vertexCount = geometry.positions.size();
    if (vertexCount > UINT32_MAX - base)
      failAt(name, "the scene has more than 2^32 - 1 vertices in total; at most that many are supported");

    // Normals go through the inverse transpose; a singular transform has none, and such a
    // primitive is flat anyway, so it is treated as having no normals.
    const bool useNormals = geometry.hasNormals && worldFromMesh.isInvertible();
    for (size_t v = 0; v < vertexCount; ++v) {
      mesh_.positions.push_back(worldFromMesh.applyToPoint(geometry.positions[v]));
      Vec3f n(0.0f);
      if (useNormals) {
        n = worldFromMesh.applyToNormal(geometry.normals[v]);
        const float len = length(n);
        if (len > 0.0f) n = n / len;  // zero normals in the file stay zero rather than become NaN
      }
      normalValues_.push_back(n);
      vertexHasNormal_.push_back(useNormals ? 1 : 0);
      // glTF puts the texture origin at the top left; geri, like OBJ, at the bottom left. The
      // flip is in float, as this reader has always done it (bit for bit the same meshes).
      if (geometry.hasTexcoords) {
        Vec2f uv(float(geometry.texcoords.at(v, 0)), float(geometry.texcoords.at(v, 1)));
        // Only the set the mesh reads, TEXCOORD_0, is transformed (untransformed files keep their floats).
        if (primitive.material >= 0 && textureTransforms_[size_t(primitive.material)].present &&
            textureTransforms_[size_t(primitive.material)].texCoord == 0) {
          double s = geometry.texcoords.at(v, 0), t = geometry.texcoords.at(v, 1);
          textureTransforms_[size_t(primitive.material)].apply(s, t);
          uv = Vec2f(float(s), float(t));
        }
        uvValues_.push_back(Vec2f(uv.x, 1.0f - uv.y));
      } else {
        uvValues_.push_back(Vec2f(0.0f, 0.0f));
      }
      colorValues_.push_back(geometry.hasColors ? geometry.colors[v] : Vec3f(1.0f));
    }
    anyNormals_ |= useNormals;
    anyUvs_ |= geometry.hasTexcoords;
    anyColors_ |= geometry.hasColors;
    colorAlphaDropped_ |= geometry.colorAlphaDropped;

    // glTF's winding is counter-clockwise in the node's frame; a mirroring transform turns it
    // clockwise in the world, so the triangle is reversed to keep its front face outward.
    const bool mirrored = worldFromMesh.determinant3x3() < 0;
    const std::vector<uint32_t>& corners = geometry.corners;
    for (size_t corner = 0; corner + 2 < corners.size(); corner += 3) {
      const uint32_t a = corners[corner], b = corners[corner + 1], c = corners[corner + 2];
      mesh_.faceSizes.push_back(3);
      mesh_.faceIndices.push_back(uint32_t(base) + a);
      mesh_.faceIndices.push_back(uint32_t(base) + (mirrored ? c : b));
      mesh_.faceIndices.push_back(uint32_t(base) + (mirrored ? b : c));
      if (!model_.materials.empty()) mesh_.faceMaterials.push_back(primitive.material);
    }
  }

  // Normals and uvs are per vertex. Primitives that lack them (while others have them) get
  // area-weighted normals from their own triangles and zero uvs, so the merged mesh stays uniform;
  // those without COLOR_0 get white, the colour glTF gives them (glTF 2.0, 3.7.2.1).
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
    if (anyColors_) mesh_.colors.values = std::move(colorValues_);
  }

  const tinygltf::Model& model_;
  const std::string& path_;
  const gltf::GltfSource source_;  // accessors and primitives, read as scene includes read them
  PolygonMesh mesh_;
  std::vector<char> visited_;
  std::vector<Vec3f> normalValues_;
  std::vector<char> vertexHasNormal_;
  std::vector<Vec2f> uvValues_;
  std::vector<TextureTransform> textureTransforms_;  // per material
  bool anyNormals_ = false;
  bool anyUvs_ = false;
  std::vector<Vec3f> colorValues_;  // COLOR_0, white for primitives without it
  bool anyColors_ = false;
  bool colorAlphaDropped_ = false;
};

// Textures are of no use to the mesh, and decoding them would only cost time and expose the
// image decoders to the input.
bool ignoreImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

}  // namespace

PolygonMesh readGltf(const std::string& path, bool binary, MeshReadWarnings& warnings) {
  const std::string problem = gltf::containerProblem(path, binary);
  if (!problem.empty()) fail(path, 0, "", problem);
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&ignoreImage, nullptr);
  tinygltf::Model model;
  std::string errors, loaderWarnings;
  bool ok = false;
  try {
    ok = gltf::loadModel(loader, model, errors, loaderWarnings, path, binary);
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

  // A mesh has no materials beyond their colours, lights or cameras: the vertex-data extensions
  // are all it implements (and KHR_texture_transform on the base colour texture, for the uvs).
  std::vector<std::string> implemented = gltf::geometryExtensions();
  implemented.push_back(kTextureTransform);
  GltfFlattener flattener(model, path);
  gltf::checkRequiredExtensions(flattener.source(), implemented);
  PolygonMesh mesh = flattener.flatten();
  std::string ignored;
  for (const std::string& extension : gltf::unimplementedExtensions(model, implemented))
    ignored += (ignored.empty() ? "extension " : ", extension ") + extension;
  if (flattener.colorAlphaDropped()) ignored += std::string(ignored.empty() ? "" : ", ") + "COLOR_0 alpha";
  if (!ignored.empty()) warnings.push_back(path + ": ignored: " + ignored);
  return mesh;
}

}  // namespace geri::meshio
