// Private to the scene module: an object's render mesh from its processed polygon mesh, shared by
// the JSON loader and the glTF importer.
#pragma once

#include "geri/geometry/mesh.h"
#include "geri/scene/scene.h"

namespace geri::detail {

// Triangulates `mesh` into object.mesh: in world space under object.worldFromObject for a still
// object, in object space for one that moves (the renderer places it per frame). Normals and
// vector attributes follow the transform; a mirroring transform flips the winding.
void setObjectMesh(Object& object, const PolygonMesh& mesh);

}  // namespace geri::detail
