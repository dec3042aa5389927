// Private to the glTF import: the file's animations (glTF 2.0, 3.11) as curves per node.
// tinygltf hands the samplers over raw; their accessors, times and interpolations are checked
// here.
#pragma once

#include "geri/scene/motion.h"
#include "gltf_file.h"

#include <optional>
#include <vector>

namespace geri::detail {

// The animation channels aimed at one node.
struct GltfNodeAnimation {
  std::optional<Track<3>> translation, scale;
  std::optional<RotationCurve> rotation;
  bool any() const { return translation || scale || rotation; }
};

// One entry per node of the file. Morph-target weights, and channels for a property another
// channel animates already, are counted in file.ignored.
std::vector<GltfNodeAnimation> readGltfAnimations(GltfFile& file);

}  // namespace geri::detail
