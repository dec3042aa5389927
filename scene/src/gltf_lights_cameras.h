// Private to the glTF import: KHR_lights_punctual lights (point, spot, directional) on the
// scene's nodes, and the camera the include asks for, each placed by its node's transform chain.
#pragma once

#include "gltf_file.h"
#include "gltf_nodes.h"

#include <cstddef>
#include <map>

namespace geri::detail {

// Adds the light on node `node`, if it has one, to file.scene with its node's placement.
void addGltfLight(GltfFile& file, const GltfNodeTree& nodes, size_t node);

// Sets file.scene's camera (and its motion) from the camera the include names by name or index.
// `cameraNodes` maps a camera index to the first node of the scene that uses it. A camera that
// is missing, orthographic or used by no node is an error at the include's "camera" key.
void selectGltfCamera(GltfFile& file, const GltfNodeTree& nodes, const std::map<int, int>& cameraNodes);

}  // namespace geri::detail
