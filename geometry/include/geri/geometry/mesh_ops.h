// Checks and conversions on PolygonMesh that every path through the geometry stage uses.
#pragma once

#include "geri/geometry/mesh.h"

#include <cstddef>
#include <string>

namespace geri {

// Throws InputError (file = `file`, element = the first offending face/vertex/corner) when an
// index is out of range, a face has fewer than 1 corner, attribute sizes disagree with the
// topology, or a position / normal / UV is NaN or infinite.
void checkMeshIndices(const PolygonMesh& mesh, const std::string& file);

// The most faces one vertex may have for curvature, simplification and Butterfly subdivision,
// whose work at a vertex grows with the neighbourhoods of its neighbours: quadratic in this
// count (a fan of 40 000 triangles took a minute to annotate with curvature). Real meshes stay
// far below it; a hub this large is a modelling accident, refused rather than waited for.
inline constexpr size_t kMaxOpVertexFaces = 4096;

// Throws InputError naming `source` and the vertex when one is used by more than
// kMaxOpVertexFaces faces; `op` names the operation in the message. Linear in the corners.
void requireModerateVertexDegree(const PolygonMesh& mesh, const char* op, const std::string& source);

// Drops faces with fewer than three distinct vertices or (numerically) zero area; returns
// how many were dropped. Keeps attributes and face materials consistent.
size_t removeDegenerateFaces(PolygonMesh& mesh);

// Gives the mesh per-vertex unit normals, each the angle-weighted mean of its incident faces'
// normals (Thürmer & Wüthrich 1998, "Computing vertex normals from polygonal facets").
// Replaces any normals the mesh had.
void computeVertexNormals(PolygonMesh& mesh);

// Splits vertices where per-corner attributes differ and triangulates every polygon (quads
// along their shorter diagonal, larger polygons by ear clipping in their best-fit plane).
TriangleMesh toTriangleMesh(const PolygonMesh& mesh);

}  // namespace geri
