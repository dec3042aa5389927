// Private to the scene module: glTF 2.0 files (.gltf, .glb) included by a scene file, into the
// scene's objects, materials, textures, lights, camera and their motion. The mapping is
// documented in docs/scene-format.md ("Including glTF").
#pragma once

#include "geri/scene/scene.h"

#include <optional>
#include <string>

namespace geri::detail {

struct GltfInclude {
  std::string path;       // resolved file path
  std::string where;      // the include's key path in the scene file, for messages
  std::string sceneFile;  // the scene file, for messages
  // The include's own transform, outermost: every node hangs below it.
  TransformLayer placement;
  // The camera to use as the scene's camera: by name, or by index into the file's cameras.
  std::optional<std::string> cameraName;
  std::optional<int> cameraIndex;
  // Multiplies KHR_lights_punctual intensities (candela for point and spot, lux for
  // directional) into geri's light intensities.
  float lightScale = 1.0f;
};

// Appends the glTF scene's meshes (one object per primitive, named "<node>/<primitive>"), the
// materials and textures they use, its punctual lights, and, if asked, a camera (replacing
// scene.camera and setting scene.cameraMotion). Nodes animated by the file's animations get
// moving placements. Throws InputError naming the file and the element for what cannot be read;
// pushes one warning per ignored feature (skins, morph targets, ...) to scene.warnings.
void importGltf(const GltfInclude& include, Scene& scene);

}  // namespace geri::detail
