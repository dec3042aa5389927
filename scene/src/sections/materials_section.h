// Private to the scene loader: the scene file's "materials" block (docs/scene-format.md,
// "materials") into the scene's materials and textures; the materials an object uses, its own
// or those its mesh file brings; and the check, once the objects are loaded, of the
// false-colour ("visualize") materials against the meshes they are used on.
#pragma once

#include "geri/geometry/mesh.h"
#include "geri/scene/scene.h"
#include "json_reader.h"
#include "sections/scene_file.h"

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace geri::detail {

// What the materials section knows beyond Scene::materials, for the objects and the final check.
struct MaterialTable {
  std::map<std::string, int> byName;              // scene material name → index
  std::map<std::string, int> meshMaterialCopies;  // "mesh path#material" → index of its scene copy
  std::vector<std::pair<int, Node>> visualized;   // false-colour materials, where they were written
  std::set<int> explicitRange;                    // ... of those, the ones with a "range"
  int defaultMaterial = -1;                       // kDefaultMaterialName's index, once an object needs it
};

// The material of what has none (an object without "material" whose mesh gives none, or none for
// some faces): a scene material's defaults, as pbrt-v4 gives such shapes its default diffuse one.
// The parentheses keep it apart from every name a scene file can give.
constexpr const char* kDefaultMaterialName = "(default)";
int defaultMaterial(Scene& scene, MaterialTable& table);
// The one warning for an object some of whose faces use it: `why` says which.
std::string defaultMaterialWarning(const Node& objectNode, const Object& object, const std::string& why);

// Appends the block's materials (and the textures they use) to the scene.
void readMaterialsSection(const Node& node, const SceneFile& file, Scene& scene, MaterialTable& table);

// The index of the material `node` names, with a did-you-mean when there is none.
int materialByName(const Node& node, const MaterialTable& table);

// Per-triangle scene materials of an object whose mesh is in object.mesh: the object's own
// (object.material), else those `source` (the mesh file at `meshPath`) brings, copied into the
// scene once per file and material.
void assignObjectMaterials(const Node& objectNode, const PolygonMesh& source, const std::string& meshPath, Object& object,
                           Scene& scene, MaterialTable& table);

// Every object a false-colour material is used on must carry its attribute as a scalar; the
// range, where not given, is taken from the values on those objects.
void checkVisualizations(Scene& scene, const MaterialTable& table);

}  // namespace geri::detail
