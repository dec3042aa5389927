// Private to the scene loader: the scene file's "camera" block (docs/scene-format.md, "camera")
// into the camera and, with an "animation", its motion.
#pragma once

#include "geri/scene/scene.h"
#include "json_reader.h"

namespace geri::detail {

// Reads `node` over the defaults in `camera`; checks that the view is well defined.
void readCameraSection(const Node& node, Camera& camera, CameraMotion& motion);

}  // namespace geri::detail
