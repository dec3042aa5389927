// Private to the scene loader: the scene file's "objects" array (docs/scene-format.md,
// "objects") into the scene's objects: their placement and animation, their mesh file, point
// cloud or built-in shape, run through the geometry stage (geometry_stage.h), and their
// materials (materials_section.h).
#pragma once

#include "geometry_stage.h"
#include "geri/scene/scene.h"
#include "json_reader.h"
#include "sections/animation_section.h"
#include "sections/materials_section.h"
#include "sections/scene_file.h"

namespace geri::detail {

// Appends the array's objects to the scene, in order; a mesh file used by several objects is
// read once.
void readObjectsSection(const Node& node, const SceneFile& file, const GeometryStage& geometryStage,
                        MaterialTable& materials, Scene& scene);

// A "transform" block (of an object or an include); `parts`, when given, receives its
// translate, rotate and scale (for an animation to start from) and `matrix` whether it was a
// matrix instead.
Transform readTransform(const Node& node, TransformParts* parts = nullptr, bool* matrix = nullptr);

}  // namespace geri::detail
