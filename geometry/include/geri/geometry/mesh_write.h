// Writing meshes to files: OBJ (no MTL), PLY and STL (binary little-endian or ASCII) and OFF, the
// counterpart of readMesh() (mesh_io.h) for the formats it reads back.
#pragma once

#include "geri/geometry/mesh.h"

#include <string>
#include <utility>
#include <vector>

namespace geri {

struct MeshWriteOptions {
  // PLY and STL: binary little-endian (true) or ASCII (false). OBJ and OFF are always text.
  bool binary = true;
};

// Writes `mesh` to `path`, choosing the format by its extension (case-insensitive):
// - .obj: v, vt, vn and f v/vt/vn lines; per-vertex and per-corner attributes both kept as
//   they are (OBJ indexes attributes per corner); vertex colours as `v x y z r g b`, sRGB in
//   [0, 1] (per-corner colours: each vertex's first corner's). Materials are not written (no MTL).
// - .ply: vertex x y z, then nx ny nz, u v and red green blue (uchar, sRGB-encoded) when the
//   mesh has them, then the mesh's vertex
//   attributes as `property float <name>` (vectors as <name>_x, <name>_y, <name>_z);
//   faces as a vertex_indices list. PLY has no per-corner attributes, so when normals, UVs or colours are
//   per corner, vertices are split where corners disagree (as toTriangleMesh() does); polygons
//   stay polygons.
// - .off: positions and faces only.
// - .stl: triangles only (polygons triangulated as toTriangleMesh() does), each with the unit
//   normal of its winding as facet normal (zero for a degenerate one) and zero attribute bytes;
//   normals, UVs and materials are not written.
// The file is written to a temporary file in the same folder and renamed into place, so `path`
// never holds partial output; missing parent folders are created. Throws InputError (naming
// `path`) for an unknown extension, a mesh that fails checkMeshIndices(), vertex attributes
// for OBJ, OFF or STL (which cannot store them), or attributes with unusable names or sizes; RuntimeError naming `path` when the file cannot be created or written.
void writeMesh(const PolygonMesh& mesh, const std::string& path, const MeshWriteOptions& options = {});

}  // namespace geri
