// glTF 2.0 includes, read through tinygltf into geri's scene: one object per mesh primitive,
// Phong materials from the metallic-roughness ones, punctual lights, a camera if asked, and the
// file's animations as moving transform chains. docs/gltf.md lists the mapping.
//
// This unit loads the file, checks what it requires, turns its primitives into objects and runs
// the parts: the node hierarchy (gltf_nodes), animations (gltf_animation), materials and
// textures (gltf_materials), lights and cameras (gltf_lights_cameras). Accessors and primitives
// are read by the geometry module's checked reader (geri/geometry/gltf_primitive.h), the one
// mesh files use too.
#include "gltf_import.h"

#include "geri/core/error.h"
#include "geri/geometry/gltf_layout.h"
#include "geri/geometry/pipeline.h"
#include "gltf_animation.h"
#include "gltf_file.h"
#include "gltf_lights_cameras.h"
#include "gltf_materials.h"
#include "gltf_nodes.h"
#include "json_reader.h"  // joinQuoted
#include "object_mesh.h"

// Debian ships tinygltf as a shared library with the implementation compiled in.
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <new>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace geri::detail {

std::string gltfIndexed(const std::string& array, size_t i) { return array + "[" + std::to_string(i) + "]"; }

Vec3f gltfVec3(const std::vector<double>& v) { return Vec3f(float(v[0]), float(v[1]), float(v[2])); }

void GltfIgnoredFeatures::add(const std::string& what, const std::string& unit, size_t count) {
  for (Entry& e : entries_)
    if (e.what == what) {
      e.count += count;
      return;
    }
  entries_.push_back({what, unit, count});
}

void GltfIgnoredFeatures::addOnce(const std::string& what) {
  for (const Entry& e : entries_)
    if (e.what == what) return;
  entries_.push_back({what, "", 1});
}

std::string GltfIgnoredFeatures::summary() const {
  std::string s;
  for (const Entry& e : entries_) {
    s += (s.empty() ? "" : ", ") + e.what + " (" + std::to_string(e.count);
    if (!e.unit.empty()) s += " " + e.unit + (e.count == 1 ? "" : "s");
    s += ")";
  }
  return s;
}

namespace {

std::string includedFrom(const GltfInclude& include) {
  return " (included from " + include.sceneFile + " at " + include.where + ")";
}

}  // namespace

GltfFile::GltfFile(const GltfInclude& include_, const tinygltf::Model& model_, Scene& scene_)
    : include(include_),
      model(model_),
      scene(scene_),
      source(model_, include_.path, gltf::ElementNames::JsonPaths, includedFrom(include_)) {}

std::string GltfFile::fileName() const { return std::filesystem::path(include.path).filename().string(); }

void GltfFile::requireNumbers(const std::vector<double>& values, size_t expected, const std::string& element,
                              const char* what) const {
  if (values.size() != expected)
    fail(element, std::string(what) + " has " + std::to_string(values.size()) + " numbers; expected " +
                      std::to_string(expected));
  for (double v : values)
    if (!std::isfinite(v)) fail(element, std::string(what) + " holds a number that is not finite");
}

namespace {

// Extensions geri implements: the vertex-data ones of the primitive reader and the scene's own;
// any other one in extensionsRequired stops the import. A new extension is one line here.
const std::vector<std::string> kSupportedExtensions = [] {
  std::vector<std::string> extensions = gltf::geometryExtensions();
  for (const char* name : {"KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_texture_transform",
                           "KHR_materials_transmission", "KHR_materials_ior"})
    extensions.push_back(name);
  return extensions;
}();

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

class GltfImporter {
 public:
  GltfImporter(const GltfInclude& include, const tinygltf::Model& model, Scene& scene)
      : file_(include, model, scene), materials_(file_) {}

  void run() {
    checkRequiredExtensions();
    noteIgnoredFileFeatures();
    GltfNodeTree nodes(file_, readGltfAnimations(file_));
    std::map<int, int> cameraNodes;  // camera index → the first scene node using it
    nodes.walkScene([&](size_t n) {
      const tinygltf::Node& node = file_.model.nodes[n];
      if (node.mesh != -1) addMeshObjects(nodes, n);
      if (node.camera != -1) {
        file_.checkIndex(node.camera, file_.model.cameras.size(), gltfIndexed("nodes", n), "camera");
        cameraNodes.emplace(node.camera, int(n));  // the first node in scene order keeps the camera
      }
      addGltfLight(file_, nodes, n);
    });
    if (file_.include.cameraName || file_.include.cameraIndex) selectGltfCamera(file_, nodes, cameraNodes);
    if (!file_.ignored.empty())
      file_.scene.warnings.push_back(file_.fileName() + ": ignored: " + file_.ignored.summary());
  }

 private:
  void checkRequiredExtensions() const { gltf::checkRequiredExtensions(file_.source, kSupportedExtensions); }

  void noteIgnoredFileFeatures() {
    const tinygltf::Model& model = file_.model;
    if (!model.skins.empty()) file_.ignored.add("skins", "", model.skins.size());
    for (const std::string& extension : model.extensionsUsed)
      if (std::find(kSupportedExtensions.begin(), kSupportedExtensions.end(), extension) == kSupportedExtensions.end())
        file_.ignored.add("extension " + extension);
    for (const tinygltf::Camera& camera : model.cameras)
      if (camera.type == "orthographic") file_.ignored.add("orthographic cameras");
  }

  // Whether the primitive's COLOR_0 is RGBA; geri reads its RGB.
  bool colorHasAlpha(const tinygltf::Primitive& primitive) const {
    const auto color = primitive.attributes.find("COLOR_0");
    const auto& accessors = file_.model.accessors;
    return color != primitive.attributes.end() && color->second >= 0 && size_t(color->second) < accessors.size() &&
           accessors[size_t(color->second)].type == TINYGLTF_TYPE_VEC4;
  }

  // The primitive as a polygon mesh in its node's space: positions, normals, uvs (v flipped:
  // glTF's t runs down the image, geri's v up; in double precision, as includes always have),
  // COLOR_0, triangles.
  static PolygonMesh primitiveMesh(const gltf::PrimitiveGeometry& geometry) {
    PolygonMesh mesh;
    mesh.positions = geometry.positions;
    if (geometry.hasNormals) mesh.normals.values = geometry.normals;
    if (geometry.hasTexcoords)
      for (size_t v = 0; v < geometry.texcoords.count; ++v)
        mesh.uvs.values.push_back(Vec2f{float(geometry.texcoords.at(v, 0)), float(1.0 - geometry.texcoords.at(v, 1))});
    if (geometry.hasColors) mesh.colors.values = geometry.colors;  // linear, as COLOR_0 is
    mesh.faceIndices = geometry.corners;
    mesh.faceSizes.assign(mesh.faceIndices.size() / 3, 3);
    return mesh;
  }

  // The primitive through the geometry stage's validation, once however many nodes use it;
  // nullptr for primitives that are skipped (points, lines, nothing left after repair).
  const PolygonMesh* preparedPrimitive(size_t meshIndex, size_t p) {
    const auto key = std::make_pair(meshIndex, p);
    if (auto it = primitives_.find(key); it != primitives_.end()) return it->second ? &*it->second : nullptr;
    std::optional<PolygonMesh>& slot = primitives_[key];
    const tinygltf::Primitive& primitive = file_.model.meshes[meshIndex].primitives[p];
    const std::string name = file_.source.primitiveName(meshIndex, p);
    if (!gltf::isTriangleMode(gltf::primitiveMode(file_.source, meshIndex, p))) {
      file_.ignored.add("point and line primitives", "primitive");
      return nullptr;
    }
    if (colorHasAlpha(primitive)) file_.ignored.add("COLOR_0 alpha", "primitive");
    if (!primitive.targets.empty()) file_.ignored.add("morph targets", "primitive");
    // The one UV set the mesh carries: the one its material's textures read.
    const int texcoordSet = materials_.texcoordSet(primitive.material);
    if (texcoordSet != 0 && !primitive.attributes.count("TEXCOORD_" + std::to_string(texcoordSet)))
      file_.ignored.add("textures on primitives without the TEXCOORD set they use (untextured)", "primitive");
    const PolygonMesh raw = primitiveMesh(gltf::readPrimitive(file_.source, meshIndex, p, texcoordSet));
    MeshValidation validation;
    PolygonMesh prepared;
    try {
      prepared = prepareMesh(raw, file_.include.path, &validation);
    } catch (const InputError& e) {
      file_.fail(name, e.problem());
    }
    if (validation.repaired())
      file_.scene.warnings.push_back(file_.include.path + ": " + name + ": " + validation.summary());
    if (prepared.faceCount() == 0) {
      file_.scene.warnings.push_back(file_.include.path + ": " + name + ": no triangles left to render; skipped");
      return nullptr;
    }
    slot = std::move(prepared);
    return &*slot;
  }

  void addMeshObjects(const GltfNodeTree& nodes, size_t n) {
    const tinygltf::Node& node = file_.model.nodes[n];
    file_.checkIndex(node.mesh, file_.model.meshes.size(), gltfIndexed("nodes", n), "mesh");
    const size_t meshIndex = size_t(node.mesh);
    const Placement placement = nodes.placementOf(n);
    const auto& primitives = file_.model.meshes[meshIndex].primitives;
    for (size_t p = 0; p < primitives.size(); ++p) {
      const PolygonMesh* mesh = preparedPrimitive(meshIndex, p);
      if (!mesh) continue;
      Object object;
      object.name = nodes.nodeName(n) + "/" + std::to_string(p);
      object.placement = placement;
      object.worldFromObject = placement.at(0);
      setObjectMesh(object, *mesh);
      object.material = materials_.materialIndex(primitives[p].material, file_.source.primitiveName(meshIndex, p));
      object.mesh.triangleMaterials.assign(object.mesh.triangleCount(), object.material);
      file_.scene.objects.push_back(std::move(object));
    }
  }

  GltfFile file_;
  GltfMaterials materials_;
  std::map<std::pair<size_t, size_t>, std::optional<PolygonMesh>> primitives_;  // (mesh, primitive)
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
  loader.SetImageLoader(&keepEncodedGltfImage, &model);
  std::string errors, warnings;
  bool ok = false;
  const bool binary = isBinaryGltf(include.path);
  const std::string problem = gltf::containerProblem(include.path, binary);
  if (!problem.empty()) throw InputError({include.path, 0, 0, ""}, problem + includedFrom(include));
  try {
    ok = gltf::loadModel(loader, model, errors, warnings, include.path, binary);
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
    throw InputError({include.path, 0, 0, ""}, message + includedFrom(include));
  }
  if (!warnings.empty()) scene.warnings.push_back(include.path + ": " + warnings);
  GltfImporter(include, model, scene).run();
}

}  // namespace geri::detail
