#include "gltf_nodes.h"

// Debian ships tinygltf as a shared library with the implementation compiled in.
#include <tiny_gltf.h>

#include <array>

namespace geri::detail {

namespace {

// Nodes nested deeper than this are refused: the transform chains are copied per object, and a
// hostile file should not make that quadratic without bound.
constexpr size_t kMaxNodeDepth = 1024;

// glTF stores quaternions as (x, y, z, w).
Quaternion quaternionXyzw(double x, double y, double z, double w) { return Quaternion{w, x, y, z}; }

}  // namespace

GltfNodeTree::GltfNodeTree(GltfFile& file, const std::vector<GltfNodeAnimation>& animations) : file_(file) {
  for (size_t n = 0; n < file_.model.nodes.size(); ++n) layers_.push_back(nodeLayer(n, animations[n]));
}

// The node's own translation, rotation and scale, checked (identity for those not given).
void GltfNodeTree::nodeTrs(size_t n, Vec3f& translation, Quaternion& rotation, Vec3f& scale) const {
  const tinygltf::Node& node = file_.model.nodes[n];
  const std::string name = gltfIndexed("nodes", n);
  translation = Vec3f(0.0f);
  rotation = Quaternion{};
  scale = Vec3f(1.0f);
  if (!node.translation.empty()) {
    file_.requireNumbers(node.translation, 3, name, "translation");
    translation = gltfVec3(node.translation);
  }
  if (!node.rotation.empty()) {
    file_.requireNumbers(node.rotation, 4, name, "rotation");
    const auto& q = node.rotation;
    if (q[0] == 0 && q[1] == 0 && q[2] == 0 && q[3] == 0)
      file_.fail(name, "rotation is the zero quaternion; expected a unit quaternion (x, y, z, w)");
    rotation = quaternionXyzw(q[0], q[1], q[2], q[3]).normalized();
  }
  if (!node.scale.empty()) {
    file_.requireNumbers(node.scale, 3, name, "scale");
    scale = gltfVec3(node.scale);
  }
}

TransformLayer GltfNodeTree::nodeLayer(size_t n, const GltfNodeAnimation& animation) const {
  const tinygltf::Node& node = file_.model.nodes[n];
  TransformLayer layer;
  if (!node.matrix.empty()) {
    file_.requireNumbers(node.matrix, 16, gltfIndexed("nodes", n), "matrix");
    std::array<double, 16> rowMajor;  // glTF matrices are column-major
    for (size_t row = 0; row < 4; ++row)
      for (size_t column = 0; column < 4; ++column) rowMajor[row * 4 + column] = node.matrix[column * 4 + row];
    layer.matrix = Transform(rowMajor);
    return layer;
  }
  Vec3f translation, scale;
  Quaternion rotation;
  nodeTrs(n, translation, rotation, scale);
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

std::vector<int> GltfNodeTree::sceneRoots() {
  const tinygltf::Model& model = file_.model;
  if (model.scenes.empty()) {
    if (!model.nodes.empty())
      file_.ignored.add("nodes outside any scene (the file has no scenes)", "node", model.nodes.size());
    return {};
  }
  const int chosen = model.defaultScene >= 0 ? model.defaultScene : 0;
  file_.checkIndex(chosen, model.scenes.size(), "scene", "scene");
  const std::vector<int>& roots = model.scenes[size_t(chosen)].nodes;
  for (int root : roots) file_.checkIndex(root, model.nodes.size(), gltfIndexed("scenes", size_t(chosen)), "node");
  return roots;
}

// Without recursion, so that a hostile depth cannot overflow the stack; every node may be
// entered once, which rules out cycles and shared subtrees.
void GltfNodeTree::walkScene(const std::function<void(size_t node)>& visit) {
  const tinygltf::Model& model = file_.model;
  parent_.assign(model.nodes.size(), -1);
  std::vector<char> visited(model.nodes.size(), 0);
  std::vector<size_t> depth(model.nodes.size(), 0);
  const std::vector<int> roots = sceneRoots();
  std::vector<int> pending(roots.rbegin(), roots.rend());
  while (!pending.empty()) {
    const size_t n = size_t(pending.back());
    pending.pop_back();
    const std::string name = gltfIndexed("nodes", n);
    if (visited[n])
      file_.fail(name, "is reached twice (it has two parents, is its own ancestor or is listed twice); expected the "
                       "nodes to form trees");
    visited[n] = 1;
    visit(n);
    const tinygltf::Node& node = model.nodes[n];
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) {
      file_.checkIndex(*it, model.nodes.size(), name, "child node");
      if (depth[n] + 1 > kMaxNodeDepth)
        file_.fail(name, "nodes are nested more than " + std::to_string(kMaxNodeDepth) + " deep");
      if (!visited[size_t(*it)]) {
        parent_[size_t(*it)] = int(n);
        depth[size_t(*it)] = depth[n] + 1;
      }
      pending.push_back(*it);
    }
  }
}

Placement GltfNodeTree::placementOf(size_t n) const {
  std::vector<TransformLayer> reversed;
  for (int k = int(n); k >= 0; k = parent_[size_t(k)]) reversed.push_back(layers_[size_t(k)]);
  Placement placement;
  placement.layers.push_back(file_.include.placement);
  placement.layers.insert(placement.layers.end(), reversed.rbegin(), reversed.rend());
  return placement;
}

std::string GltfNodeTree::nodeName(size_t n) const {
  return file_.model.nodes[n].name.empty() ? "node#" + std::to_string(n) : file_.model.nodes[n].name;
}

}  // namespace geri::detail
