// Private to the glTF import: the node hierarchy. Each node is one layer of a transform chain
// (its matrix, or T·R·S, or curves where an animation drives it); the default scene (or scene 0)
// is walked from its roots, and a node's placement is the chain from the include's own
// transform down to the node.
#pragma once

#include "geri/scene/motion.h"
#include "gltf_animation.h"
#include "gltf_file.h"

#include <functional>
#include <string>
#include <vector>

namespace geri::detail {

class GltfNodeTree {
 public:
  // Reads every node's layer: a still node's matrix, an animated one's curves (`animations`,
  // one per node) with the node's own values as constants for what no channel animates.
  GltfNodeTree(GltfFile& file, const std::vector<GltfNodeAnimation>& animations);

  // Calls visit(n) for each node of the scene, depth first, children in file order. The nodes
  // must form trees (a node reached twice is an error) at most 1024 deep; a file without scenes
  // contributes nothing (counted in file.ignored). A node's ancestors are known when it is
  // visited, so visit may ask for its placement.
  void walkScene(const std::function<void(size_t node)>& visit);

  // The include's transform, then the node's ancestors from the root down, then the node itself.
  Placement placementOf(size_t node) const;
  // The node's name, or node#<index> for an unnamed one.
  std::string nodeName(size_t node) const;

 private:
  TransformLayer nodeLayer(size_t n, const GltfNodeAnimation& animation) const;
  void nodeTrs(size_t n, Vec3f& translation, Quaternion& rotation, Vec3f& scale) const;
  std::vector<int> sceneRoots();

  GltfFile& file_;
  std::vector<TransformLayer> layers_;  // per node
  std::vector<int> parent_;             // per node, −1 for roots and nodes outside the scene
};

}  // namespace geri::detail
