// Reading meshes from files: OBJ (with its MTL), PLY (ASCII and binary), OFF, glTF 2.0 (.gltf/.glb).
#pragma once

#include "geri/geometry/mesh.h"

#include <string>

namespace geri {

// Reads the mesh at `path`, choosing the format by its extension (case-insensitive).
// Throws InputError naming the file (and the line or element where known) when the file cannot
// be read, is malformed, has out-of-range indices or non-finite coordinates, or has no faces. The result has
// passed checkMeshIndices() (mesh_ops.h). Faces are returned as the file has them, degenerate
// ones included: removing them is the caller's decision.
PolygonMesh readMesh(const std::string& path);

}  // namespace geri
