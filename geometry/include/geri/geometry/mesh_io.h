// Reading meshes from files: OBJ (with its MTL), PLY (ASCII and binary), OFF, STL (binary and
// ASCII, corners welded), glTF 2.0 (.gltf/.glb). What each reads, ignores and refuses: docs/mesh-formats.md.
#pragma once

#include "geri/geometry/mesh.h"

#include <string>
#include <vector>

namespace geri {

// What a reader read past in a valid file (a PLY header line that is no keyword, an MTL file
// that is missing): one line each, starting with the file's path, for the caller to show.
using MeshReadWarnings = std::vector<std::string>;

// Reads the mesh at `path`, choosing the format by its extension (case-insensitive).
// Throws InputError naming the file (and the line or element where known) when the file cannot
// be read, is malformed, has out-of-range indices or non-finite coordinates, or has no faces. The result has
// passed checkMeshIndices() (mesh_ops.h). Faces are returned as the file has them, degenerate
// ones included: removing them is the caller's decision. What was read past in a valid file
// goes to `warnings` when given (and is dropped otherwise).
PolygonMesh readMesh(const std::string& path, MeshReadWarnings* warnings = nullptr);

}  // namespace geri
