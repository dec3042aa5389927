// Private to the scene loader, the animation section: the "animation" blocks of the camera,
// lights, materials and objects sections (docs/scene-format.md, "Animation") into the motion
// model of motion.h. Every key is checked as the rest of the format is: located errors,
// unknown keys refused.
#pragma once

#include "geri/scene/scene.h"
#include "json_reader.h"

namespace geri::detail {

// The parts of a static "transform" an animation starts from.
struct TransformParts {
  Vec3f translate{0.0f};
  Quaternion rotate;
  Vec3f scale{1.0f};
};

// An object's "animation" (keyframes of translate/rotate/scale, or a "path" or "spacetime"
// shorthand) over the object's static transform parts.
TransformLayer readObjectAnimation(const Node& node, const TransformParts& still);
CameraMotion readCameraAnimation(const Node& node, const Camera& still);
LightMotion readLightAnimation(const Node& node, const Light& still);
MaterialMotion readMaterialAnimation(const Node& node);

// A rotation value: {"quaternion": [w, x, y, z]} or {"axis": [x, y, z], "angle": degrees}.
Quaternion readRotation(const Node& node);

}  // namespace geri::detail
