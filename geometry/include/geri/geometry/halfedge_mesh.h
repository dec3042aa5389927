// A half-edge mesh: vertex → one outgoing half-edge, face → one of its half-edges, half-edge →
// next, twin, face, target vertex. The modified Butterfly scheme and prepareMesh's validation
// use it; the other algorithms walk one-rings through the shared compressed-row adjacency
// (geometry/src/mesh/vertex_adjacency.h) instead. Boundaries are
// closed by explicit boundary half-edges (face == kInvalid), so every half-edge has a twin and
// boundary loops can be walked like faces. Built from a PolygonMesh after validation and the
// safe repairs (see MeshValidation); converted back for the renderer and for writing files.
#pragma once

#include "geri/core/vec.h"
#include "geri/geometry/mesh.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace geri {

// What validation of an indexed mesh found, and what was repaired. Counts are of the input.
struct MeshValidation {
  size_t vertices = 0, faces = 0;
  size_t degenerateFaces = 0;       // fewer than 3 distinct vertices or zero area: dropped
  size_t isolatedVertices = 0;      // used by no face: dropped
  size_t nonManifoldEdges = 0;      // edges with more than two faces ("fins"): not repairable
  size_t nonManifoldVertices = 0;   // vertices whose faces form more than one fan: split
  size_t flippedFaces = 0;          // faces turned to agree with their neighbours' orientation
  size_t boundaryEdges = 0;         // edges with one face (a property, not a defect)
  size_t boundaryLoops = 0;
  bool orientable = true;           // false: no consistent orientation exists (Möbius strip)

  bool repaired() const { return degenerateFaces || isolatedVertices || nonManifoldVertices || flippedFaces; }
  bool repairable() const { return nonManifoldEdges == 0 && orientable; }
  // One line with every non-zero count, e.g. "2 degenerate faces dropped, 1 non-manifold vertex split".
  std::string summary() const;
};

// Per-vertex and per-corner (per half-edge, for the half-edge that points at the corner's
// vertex inside its face) attributes by name: "normal", "uv", "color".
// Per-corner arrays have one value per half-edge; boundary half-edges (no corner) hold T{}.
template <class T>
using AttributeMap = std::map<std::string, std::vector<T>>;

class HalfEdgeMesh {
 public:
  using Index = uint32_t;
  static constexpr Index kInvalid = 0xFFFFFFFFu;

  struct HalfEdge {
    Index next = kInvalid;
    Index twin = kInvalid;
    Index face = kInvalid;    // kInvalid for boundary half-edges
    Index target = kInvalid;  // the vertex it points to
  };

  // Validates `mesh`, applies the safe repairs and builds the half-edge structure. Throws
  // InputError (file = `source`, element = the first offending edge in input vertex indices,
  // "edge 12–57") when the mesh has non-manifold edges or is not orientable, and what
  // checkMeshIndices throws; `validation` (if given) receives the findings, also before a throw.
  // Normals and UVs (per vertex or per corner) become the attributes "normal" and "uv":
  // normals in vertexVec3 or cornerVec3 as the input has them, UVs always in cornerVec2 (per-vertex
  // UVs are copied to their corners, and toPolygons gives them back per vertex). Faces keep their
  // order; a flipped face keeps its first corner and reverses the others, and its normals are
  // left as given. Vertex colours become "color", in vertexVec3 or cornerVec3 as normals do.
  // Vertices keep their order, minus the isolated ones; split-off copies of
  // non-manifold vertices come after them.
  static HalfEdgeMesh fromPolygons(const PolygonMesh& mesh, const std::string& source,
                                   MeshValidation* validation = nullptr);
  // Only the findings, without building or throwing: for `geri mesh info`. Expects in-range
  // indices (checkMeshIndices; readMesh's output has them).
  static MeshValidation validate(const PolygonMesh& mesh);

  // Back to indexed polygons. Per-corner attributes stay per corner (corners of one vertex with
  // equal values share one value); per-vertex ones per vertex. "normal" comes from cornerVec3 if
  // present, else from vertexVec3; "color" likewise; "uv" from cornerVec2. Other attributes have no place there.
  PolygonMesh toPolygons() const;

  size_t vertexCount() const { return positions_.size(); }
  size_t faceCount() const { return faceHalfEdge_.size(); }
  size_t halfEdgeCount() const { return halfEdges_.size(); }
  size_t edgeCount() const { return halfEdges_.size() / 2; }

  const Vec3f& position(Index v) const { return positions_[v]; }
  Vec3f& position(Index v) { return positions_[v]; }
  const std::vector<Vec3f>& positions() const { return positions_; }

  Index next(Index h) const { return halfEdges_[h].next; }
  Index twin(Index h) const { return halfEdges_[h].twin; }
  Index face(Index h) const { return halfEdges_[h].face; }
  Index target(Index h) const { return halfEdges_[h].target; }
  Index source(Index h) const { return halfEdges_[halfEdges_[h].twin].target; }
  Index prev(Index h) const;  // walks the face (or boundary loop): O(face size)
  bool isBoundary(Index h) const { return halfEdges_[h].face == kInvalid; }
  bool isBoundaryEdge(Index h) const { return isBoundary(h) || isBoundary(twin(h)); }

  // An outgoing half-edge of v. For a boundary vertex it is the outgoing boundary half-edge
  // (face == kInvalid), so a walk of the one-ring starts and ends at the boundary.
  // kInvalid for isolated vertices (which fromPolygons drops).
  Index vertexHalfEdge(Index v) const { return vertexHalfEdge_[v]; }
  Index faceHalfEdge(Index f) const { return faceHalfEdge_[f]; }
  bool isBoundaryVertex(Index v) const;
  size_t valence(Index v) const;
  size_t faceSize(Index f) const;

  // Calls visit(h) for each outgoing half-edge of v (h → next(twin(h))), starting at
  // vertexHalfEdge(v). That is clockwise seen from the front, the side from which faces wind
  // counter-clockwise (as pmp's cw_rotated_halfedge); reverse the sequence for counter-clockwise.
  template <class Visit>
  void forEachOutgoing(Index v, Visit visit) const {
    const Index first = vertexHalfEdge_[v];
    if (first == kInvalid) return;
    Index h = first;
    do {
      visit(h);
      h = halfEdges_[halfEdges_[h].twin].next;
    } while (h != first);
  }
  // Calls visit(h) for each half-edge of face f (or of the boundary loop through h), in order.
  template <class Visit>
  void forEachFaceHalfEdge(Index f, Visit visit) const {
    const Index first = faceHalfEdge_[f];
    Index h = first;
    do {
      visit(h);
      h = halfEdges_[h].next;
    } while (h != first);
  }

  // Each boundary loop as its boundary half-edges in order.
  std::vector<std::vector<Index>> boundaryLoops() const;
  size_t connectedComponents() const;
  // V − E + F.
  long eulerCharacteristic() const;
  // Of an orientable surface: (2·components − χ − boundary loops) / 2.
  long genus() const;

  AttributeMap<Vec3f> vertexVec3;    // "normal", ...
  AttributeMap<Vec3f> cornerVec3;    // "normal" when normals were per corner
  AttributeMap<Vec2f> cornerVec2;    // "uv" (per corner, so seams stay seams)
  // Per-face material index (empty or one per face), carried through as PolygonMesh has it.
  std::vector<int32_t> faceMaterials;
  std::vector<MeshMaterial> materials;

 private:
  std::vector<Vec3f> positions_;
  std::vector<HalfEdge> halfEdges_;
  std::vector<Index> vertexHalfEdge_;
  std::vector<Index> faceHalfEdge_;
  bool uvsPerVertex_ = false;  // the input's UVs were per vertex: toPolygons returns them so
                               // while every vertex still has a single UV
};

}  // namespace geri
