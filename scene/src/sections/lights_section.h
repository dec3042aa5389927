// Private to the scene loader: the scene file's "lights" array (docs/scene-format.md, "lights")
// into the scene's lights and their motion, and the check, once the objects are loaded, that
// every "object" light names an object that can emit.
#pragma once

#include "geri/scene/scene.h"
#include "json_reader.h"

#include <cstddef>
#include <utility>
#include <vector>

namespace geri::detail {

// The "object" lights, by index in Scene::lights, with the node naming their object.
using ObjectLights = std::vector<std::pair<size_t, Node>>;

// Appends the array's lights to the scene; the "object" lights, resolved only once the objects
// are read, are appended to `objectLights`.
void readLightsSection(const Node& node, Scene& scene, ObjectLights& objectLights);

// An "object" light names a mesh or sphere object whose materials emit; sets Light::object.
void checkObjectLights(Scene& scene, const ObjectLights& objectLights);

}  // namespace geri::detail
