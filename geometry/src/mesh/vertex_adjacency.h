// How to walk a one-ring in the geometry stage: a vertex's corners and a vertex's neighbours,
// in compressed rows (CSR), built once from a face list that does not change afterwards.
// Reconstruction (its umbrella relaxation) and subdivision's crease checks walk one-rings
// through it. Curvature builds the same rows fused with its per-vertex geometry pass, which is
// faster (see CurvatureMesh); simplification keeps per-vertex corner lists, spliced at each
// collapse, since its topology changes as it goes; Butterfly and prepareMesh walk HalfEdgeMesh.
#pragma once

#include "common/huge_page_allocator.h"

#include "geri/geometry/mesh.h"

#include <cstddef>
#include <cstdint>

namespace geri::detail {

struct VertexAdjacency {
  // Vertex v's corners, corners[cornerStart[v] .. cornerStart[v + 1]): indices into the face
  // index list (for triangles 3·t + j), in increasing order, so in face order.
  LargeVector<uint32_t> cornerStart, corners;
  // Vertex v's neighbours along face edges, neighbours[neighbourStart[v] .. neighbourStart[v + 1]),
  // in increasing vertex order, each once. A corner adds the previous and next vertex of its
  // face unless two of the three coincide (a degenerate face adds nothing).
  LargeVector<uint32_t> neighbourStart, neighbours;

  size_t vertexCount() const { return cornerStart.empty() ? 0 : cornerStart.size() - 1; }
  const uint32_t* cornersBegin(uint32_t v) const { return corners.data() + cornerStart[v]; }
  const uint32_t* cornersEnd(uint32_t v) const { return corners.data() + cornerStart[v + 1]; }
  const uint32_t* neighboursBegin(uint32_t v) const { return neighbours.data() + neighbourStart[v]; }
  const uint32_t* neighboursEnd(uint32_t v) const { return neighbours.data() + neighbourStart[v + 1]; }
  uint32_t neighbourCount(uint32_t v) const { return neighbourStart[v + 1] - neighbourStart[v]; }
};

// Of `triangleCount` triangles, 3 indices each, every index below `vertexCount` (the caller
// checks that).
VertexAdjacency triangleAdjacency(const uint32_t* triangles, size_t triangleCount, size_t vertexCount);

enum class AdjacencyRows { Corners, CornersAndNeighbours };

// Of a polygon mesh's faces (positions give the vertex count; indices must be in range, as
// checkMeshIndices ensures). With AdjacencyRows::Corners, neighbourStart and neighbours stay empty.
VertexAdjacency polygonAdjacency(const PolygonMesh& mesh, AdjacencyRows rows);

}  // namespace geri::detail
