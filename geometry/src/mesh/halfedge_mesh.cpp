#include "geri/geometry/halfedge_mesh.h"

#include "geri/core/error.h"
#include "geri/geometry/mesh_ops.h"

#include <algorithm>
#include <cstring>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace geri {

namespace {

using Index = HalfEdgeMesh::Index;
constexpr Index kInvalid = HalfEdgeMesh::kInvalid;
// edgeTwin of a corner edge whose undirected edge has more than two faces.
constexpr Index kNonManifold = kInvalid - 1;

std::string edgeName(uint32_t a, uint32_t b) {
  return "edge " + std::to_string(std::min(a, b)) + "\u2013" + std::to_string(std::max(a, b));
}

std::string counted(size_t n, const char* singular, const char* plural, const char* what) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural) + what;
}

// Disjoint sets with path halving; the root of a set is its smallest element, so the result
// does not depend on the order of the unions.
class DisjointSets {
 public:
  // `storage` lends its memory (fresh pages are slow to fault in at millions of elements).
  DisjointSets(std::vector<Index> storage, size_t n) : parent_(std::move(storage)) {
    parent_.resize(n);
    for (size_t i = 0; i < n; ++i) parent_[i] = Index(i);
  }
  Index find(Index i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }
  void unite(Index a, Index b) {
    a = find(a);
    b = find(b);
    if (a < b)
      parent_[b] = a;
    else if (b < a)
      parent_[a] = b;
  }

 private:
  std::vector<Index> parent_;
};

// Faces as ranges of corners: face f is corners [start(f), start(f) + size(f)). Meshes whose
// faces all have one size (triangles, quads) need no tables, which matters at millions of faces.
class CornerLayout {
 public:
  explicit CornerLayout(const std::vector<uint32_t>& faceSizes) {
    uniform_ = faceSizes.empty() ? 3 : faceSizes[0];
    for (uint32_t n : faceSizes)
      if (n != uniform_) {
        uniform_ = 0;
        break;
      }
    if (uniform_) return;
    start_.resize(faceSizes.size() + 1);
    Index corner = 0;
    for (size_t f = 0; f < faceSizes.size(); ++f) {
      start_[f] = corner;
      corner += faceSizes[f];
    }
    start_.back() = corner;
    face_.resize(corner);
    for (size_t f = 0; f < faceSizes.size(); ++f)
      std::fill(face_.begin() + start_[f], face_.begin() + start_[f + 1], Index(f));
  }
  Index start(Index f) const { return uniform_ ? f * uniform_ : start_[f]; }
  Index size(Index f) const { return uniform_ ? uniform_ : start_[f + 1] - start_[f]; }
  Index face(Index c) const { return uniform_ ? c / uniform_ : face_[c]; }
  Index next(Index c) const {
    if (uniform_) return (c + 1) % uniform_ == 0 ? c + 1 - uniform_ : c + 1;
    const Index f = face_[c];
    return c + 1 == start_[f + 1] ? start_[f] : c + 1;
  }

 private:
  Index uniform_ = 0;
  std::vector<Index> start_, face_;
};

// Twice the vector area of a polygon (Newell's method).
Vec3f polygonAreaVector(const std::vector<Vec3f>& p, const uint32_t* idx, uint32_t n) {
  Vec3f sum(0.0f);
  for (uint32_t i = 0; i < n; ++i) sum += cross(p[idx[i]], p[idx[(i + 1) % n]]);
  return sum;
}

// removeDegenerateFaces' rule (mesh_ops.cpp), restated so that a clean mesh is analysed in place
// instead of copied; removeDegenerateFaces still does the dropping, and the tests pin the two
// rules together.
bool isDegenerate(const std::vector<Vec3f>& positions, const uint32_t* idx, uint32_t n) {
  uint32_t seen[2] = {0, 0};
  size_t distinct = 0;
  for (uint32_t i = 0; i < n && distinct < 3; ++i)
    if (distinct == 0 || (idx[i] != seen[0] && (distinct == 1 || idx[i] != seen[1]))) {
      if (distinct < 2) seen[distinct] = idx[i];
      ++distinct;
    }
  if (distinct < 3) return true;
  float longest2 = 0;
  for (uint32_t i = 0; i < n; ++i) {
    const Vec3f e = positions[idx[(i + 1) % n]] - positions[idx[i]];
    longest2 = std::max(longest2, dot(e, e));
  }
  return !(length(polygonAreaVector(positions, idx, n)) > 1e-12f * longest2);
}

bool hasRepeatedCorner(const uint32_t* idx, uint32_t n) {
  for (uint32_t i = 0; i + 1 < n; ++i)
    if (idx[i] == idx[i + 1]) return true;
  return n > 1 && idx[0] == idx[n - 1];
}

// Removes a corner that repeats the vertex of the corner before it (a a b c → a b c), with its
// per-corner attribute indices: the zero-length edge it makes has no place in a half-edge mesh.
// It changes neither the face's area nor its distinct vertices, so it is not a repair we count.
void collapseRepeatedCorners(PolygonMesh& mesh) {
  const bool normalsPerCorner = mesh.normals.perCorner(), uvsPerCorner = mesh.uvs.perCorner();
  const bool colorsPerCorner = mesh.colors.perCorner();
  size_t read = 0, write = 0;
  for (uint32_t& size : mesh.faceSizes) {
    const size_t begin = read, end = read + size;
    const size_t writeBegin = write;
    for (size_t c = begin; c < end; ++c) {
      const uint32_t v = mesh.faceIndices[c];
      if (write > writeBegin && mesh.faceIndices[write - 1] == v) continue;
      if (c + 1 == end && write > writeBegin && mesh.faceIndices[writeBegin] == v) continue;
      mesh.faceIndices[write] = v;
      if (normalsPerCorner) mesh.normals.indices[write] = mesh.normals.indices[c];
      if (uvsPerCorner) mesh.uvs.indices[write] = mesh.uvs.indices[c];
      if (colorsPerCorner) mesh.colors.indices[write] = mesh.colors.indices[c];
      ++write;
    }
    read = end;
    size = uint32_t(write - writeBegin);
  }
  mesh.faceIndices.resize(write);
  if (normalsPerCorner) mesh.normals.indices.resize(write);
  if (uvsPerCorner) mesh.uvs.indices.resize(write);
  if (colorsPerCorner) mesh.colors.indices.resize(write);
}

// Everything validation finds, kept so that fromPolygons can build from it. A "corner edge" c
// runs from corner c to the next corner of its face as the input winds it.
struct Analysis {
  const PolygonMesh* input = nullptr;
  std::optional<PolygonMesh> repairedCopy;  // when faces had to be dropped or corners collapsed
  std::optional<CornerLayout> corners;
  std::vector<Index> edgeTwin;            // the other corner edge on c's edge; kInvalid: boundary
  std::vector<uint8_t> faceFlags;         // kFlipped: reverse the face to agree with its neighbours
  std::vector<Index> cornerVertex;        // output vertex of each corner (isolated dropped, fans split)
  std::vector<Index> vertexOrigin;        // the input vertex each output vertex copies
  Index firstNonManifoldEdge = kInvalid;  // the corner edge, earliest in face order
  size_t firstNonManifoldFaces = 0;
  Index firstOrientationConflict = kInvalid;  // a corner edge where the orientation walk met itself
  MeshValidation validation;

  static constexpr uint8_t kFlipped = 1, kReached = 2;
  const PolygonMesh& mesh() const { return repairedCopy ? *repairedCopy : *input; }
  bool flipped(Index f) const { return faceFlags[f] & kFlipped; }
};

// Pairs corner edges on the same undirected edge by bucketing them by their smaller vertex
// (CSR arrays) and sorting each small bucket by the larger one: linear in the corner count,
// with no hashing. Edges with more than two corner edges are non-manifold; `finLinks` gets
// (first, other) pairs of each such group so the vertex fans can still be traced through them.
// Returns the bucket array, for splitFans to reuse its memory.
std::vector<Index> matchEdges(Analysis& a, std::vector<std::pair<Index, Index>>& finLinks) {
  const std::vector<uint32_t>& vertexOf = a.mesh().faceIndices;
  const CornerLayout& layout = *a.corners;
  const size_t corners = vertexOf.size(), vertices = a.mesh().positions.size();
  std::vector<Index> bucketEnd(vertices + 1, 0);
  for (Index c = 0; c < corners; ++c) ++bucketEnd[std::min(vertexOf[c], vertexOf[layout.next(c)]) + 1];
  for (size_t v = 0; v < vertices; ++v) bucketEnd[v + 1] += bucketEnd[v];
  std::vector<Index> buckets(corners);
  for (Index c = 0; c < corners; ++c) buckets[bucketEnd[std::min(vertexOf[c], vertexOf[layout.next(c)])]++] = c;
  // bucketEnd[v] is now where bucket v ends (and bucket v + 1 starts).

  a.edgeTwin.assign(corners, kInvalid);
  MeshValidation& v = a.validation;
  struct EdgeEnd {
    Index other, corner;
  };
  std::vector<EdgeEnd> bucket;
  for (size_t vertex = 0; vertex < vertices; ++vertex) {
    bucket.clear();
    for (Index i = vertex ? bucketEnd[vertex - 1] : 0; i < bucketEnd[vertex]; ++i) {
      const Index c = buckets[i];
      bucket.push_back({std::max(vertexOf[c], vertexOf[layout.next(c)]), c});
    }
    // Corners went in ascending, so a stable order by the other vertex keeps them ascending.
    // Buckets hold a vertex's few edges: insertion sort.
    for (size_t i = 1; i < bucket.size(); ++i)
      for (size_t j = i; j > 0 && bucket[j - 1].other > bucket[j].other; --j) std::swap(bucket[j - 1], bucket[j]);
    for (size_t group = 0; group < bucket.size();) {
      size_t groupEnd = group + 1;
      while (groupEnd < bucket.size() && bucket[groupEnd].other == bucket[group].other) ++groupEnd;
      const size_t count = groupEnd - group;
      if (count == 1) {
        ++v.boundaryEdges;
      } else if (count == 2) {
        a.edgeTwin[bucket[group].corner] = bucket[group + 1].corner;
        a.edgeTwin[bucket[group + 1].corner] = bucket[group].corner;
      } else {
        ++v.nonManifoldEdges;
        for (size_t e = group; e < groupEnd; ++e) {
          a.edgeTwin[bucket[e].corner] = kNonManifold;
          if (e != group) finLinks.emplace_back(bucket[group].corner, bucket[e].corner);
        }
        if (bucket[group].corner < a.firstNonManifoldEdge) {
          a.firstNonManifoldEdge = bucket[group].corner;
          a.firstNonManifoldFaces = count;
        }
      }
      group = groupEnd;
    }
  }
  return buckets;
}

// Breadth-first over the faces of each edge-connected component, giving each face the winding
// its first-reached neighbour implies. Where the walk meets a face again with the opposite
// winding, the component is not orientable and keeps its windings. In an orientable component
// the minority is flipped, so a mostly consistent mesh keeps its majority's winding.
void orientFaces(Analysis& a) {
  const std::vector<uint32_t>& vertexOf = a.mesh().faceIndices;
  const CornerLayout& layout = *a.corners;
  const Index faces = Index(a.mesh().faceCount());
  MeshValidation& v = a.validation;
  std::vector<uint8_t>& flags = a.faceFlags;
  flags.assign(faces, 0);
  std::vector<Index> queue;
  queue.reserve(faces);
  for (Index seed = 0; seed < faces; ++seed) {
    if (flags[seed] & Analysis::kReached) continue;
    const size_t componentBegin = queue.size();
    queue.push_back(seed);
    flags[seed] = Analysis::kReached;
    bool orientable = true;
    for (size_t i = componentBegin; i < queue.size(); ++i) {
      const Index f = queue[i], begin = layout.start(f), end = begin + layout.size(f);
      for (Index c = begin; c < end; ++c) {
        const Index t = a.edgeTwin[c];
        if (t >= kNonManifold) continue;
        const Index g = layout.face(t);
        // Both corner edges start at the same vertex: they run the same way, so the faces disagree.
        const uint8_t want = (flags[f] & Analysis::kFlipped) ^ uint8_t(vertexOf[c] == vertexOf[t]);
        if (!(flags[g] & Analysis::kReached)) {
          flags[g] = Analysis::kReached | want;
          queue.push_back(g);
        } else if ((flags[g] & Analysis::kFlipped) != want) {
          orientable = false;
          if (a.firstOrientationConflict == kInvalid) a.firstOrientationConflict = c;
        }
      }
    }
    const size_t componentSize = queue.size() - componentBegin;
    size_t flips = 0;
    for (size_t i = componentBegin; i < queue.size(); ++i) flips += flags[queue[i]] & Analysis::kFlipped;
    if (!orientable) {
      v.orientable = false;
      for (size_t i = componentBegin; i < queue.size(); ++i) flags[queue[i]] &= uint8_t(~Analysis::kFlipped);
    } else if (2 * flips > componentSize) {
      for (size_t i = componentBegin; i < queue.size(); ++i) flags[queue[i]] ^= Analysis::kFlipped;
      v.flippedFaces += componentSize - flips;
    } else {
      v.flippedFaces += flips;
    }
  }
}

// The faces around a vertex form fans: corners joined across the edges they share. Corners are
// joined across every manifold edge (either way round, so the orientation does not matter) and
// across non-manifold ones too, so that a fin is reported as an edge defect only. Each fan after
// the first of a vertex becomes a new vertex, appended after the used input vertices.
void splitFans(Analysis& a, const std::vector<std::pair<Index, Index>>& finLinks, std::vector<Index> scratch) {
  const std::vector<uint32_t>& vertexOf = a.mesh().faceIndices;
  const CornerLayout& layout = *a.corners;
  const size_t corners = vertexOf.size(), vertices = a.mesh().positions.size();
  MeshValidation& v = a.validation;

  DisjointSets fans(std::move(scratch), corners);
  auto joinAlongEdge = [&](Index c, Index t) {
    if (vertexOf[c] == vertexOf[t]) {
      fans.unite(c, t);
      fans.unite(layout.next(c), layout.next(t));
    } else {
      fans.unite(c, layout.next(t));
      fans.unite(layout.next(c), t);
    }
  };
  for (Index c = 0; c < corners; ++c) {
    const Index t = a.edgeTwin[c];
    if (t < kNonManifold && c < t) joinAlongEdge(c, t);
  }
  for (const auto& [c, t] : finLinks) joinAlongEdge(c, t);

  std::vector<Index> newIndex(vertices, kInvalid);
  for (uint32_t vertex : vertexOf) newIndex[vertex] = 0;
  a.vertexOrigin.clear();
  for (size_t vertex = 0; vertex < vertices; ++vertex)
    if (newIndex[vertex] == 0) {
      newIndex[vertex] = Index(a.vertexOrigin.size());
      a.vertexOrigin.push_back(Index(vertex));
    }
  v.isolatedVertices = vertices - a.vertexOrigin.size();

  // A fan's root is its smallest corner, so walking the corners in order meets each root before
  // the rest of its fan.
  enum : uint8_t { kNoFan, kOneFan, kSplit };
  std::vector<uint8_t> fanState(vertices, kNoFan);
  a.cornerVertex.resize(corners);
  for (Index c = 0; c < corners; ++c) {
    const Index root = fans.find(c);
    if (root != c) {
      a.cornerVertex[c] = a.cornerVertex[root];
      continue;
    }
    const uint32_t vertex = vertexOf[c];
    if (fanState[vertex] == kNoFan) {
      fanState[vertex] = kOneFan;
      a.cornerVertex[c] = newIndex[vertex];
    } else {
      if (fanState[vertex] == kOneFan) ++v.nonManifoldVertices;
      fanState[vertex] = kSplit;
      a.cornerVertex[c] = Index(a.vertexOrigin.size());
      a.vertexOrigin.push_back(vertex);
    }
  }
}

// Boundary loops of the repaired surface: the connected pieces of the graph of boundary edges
// over the split vertices. Every boundary vertex has two boundary edges there, so each piece is
// one loop; counting undirected pieces also works where no orientation exists.
void countBoundaryLoops(Analysis& a) {
  const size_t corners = a.cornerVertex.size(), vertices = a.vertexOrigin.size();
  DisjointSets loops({}, vertices);
  std::vector<uint8_t> onBoundary(vertices, 0);
  for (Index c = 0; c < corners; ++c) {
    if (a.edgeTwin[c] != kInvalid) continue;
    const Index u = a.cornerVertex[c], w = a.cornerVertex[a.corners->next(c)];
    onBoundary[u] = onBoundary[w] = 1;
    loops.unite(u, w);
  }
  for (Index vertex = 0; vertex < vertices; ++vertex)
    if (onBoundary[vertex] && loops.find(vertex) == vertex) ++a.validation.boundaryLoops;
}

// Validation and the plan of the repairs, in the order they depend on each other: degenerate
// faces go first (they would add false edges), then edges are matched, orientation fixed, and
// fans split (which needs the matched edges, not the orientation) together with dropping the
// vertices no face uses. Nothing here throws. `input` must outlive the result.
Analysis analyze(const PolygonMesh& input) {
  Analysis a;
  a.input = &input;
  a.validation.vertices = input.positions.size();
  a.validation.faces = input.faceCount();
  bool degenerate = false, repeated = false;
  size_t corner = 0;
  for (uint32_t n : input.faceSizes) {
    const uint32_t* idx = input.faceIndices.data() + corner;
    corner += n;
    degenerate = degenerate || isDegenerate(input.positions, idx, n);
    repeated = repeated || hasRepeatedCorner(idx, n);
  }
  if (degenerate || repeated) {
    a.repairedCopy = input;
    a.validation.degenerateFaces = removeDegenerateFaces(*a.repairedCopy);
    collapseRepeatedCorners(*a.repairedCopy);
  }
  a.corners.emplace(a.mesh().faceSizes);
  std::vector<std::pair<Index, Index>> finLinks;
  std::vector<Index> scratch = matchEdges(a, finLinks);
  orientFaces(a);
  splitFans(a, finLinks, std::move(scratch));
  countBoundaryLoops(a);
  return a;
}

// Per-half-edge values back to a CornerAttribute: corners of one vertex with equal values share
// one value, so the renderer does not split vertices that were never seams. With `preferPerVertex`
// and one value per vertex the result is per vertex.
template <class T>
CornerAttribute<T> cornerAttributeFrom(const HalfEdgeMesh& mesh, const std::vector<T>& halfEdgeValues,
                                       const std::vector<Index>& cornerHalfEdges, bool preferPerVertex) {
  auto same = [](const T& x, const T& y) { return std::memcmp(&x, &y, sizeof(T)) == 0; };
  std::vector<Index> valueOf(mesh.halfEdgeCount(), kInvalid);
  std::vector<T> values;
  std::vector<std::pair<T, Index>> distinct;  // of the current vertex
  bool onePerVertex = true;
  for (Index v = 0; v < mesh.vertexCount(); ++v) {
    distinct.clear();
    mesh.forEachOutgoing(v, [&](Index out) {
      const Index in = mesh.twin(out);
      if (mesh.isBoundary(in)) return;
      const T& value = halfEdgeValues[in];
      auto found = std::find_if(distinct.begin(), distinct.end(),
                                [&](const std::pair<T, Index>& d) { return same(d.first, value); });
      if (found == distinct.end()) {
        distinct.emplace_back(value, Index(values.size()));
        values.push_back(value);
        found = distinct.end() - 1;
      }
      valueOf[in] = found->second;
    });
    if (distinct.size() > 1) onePerVertex = false;
  }
  CornerAttribute<T> attribute;
  if (preferPerVertex && onePerVertex) {
    attribute.values.assign(mesh.vertexCount(), T{});
    for (Index h : cornerHalfEdges) attribute.values[mesh.target(h)] = halfEdgeValues[h];
    return attribute;
  }
  attribute.values = std::move(values);
  attribute.indices.reserve(cornerHalfEdges.size());
  for (Index h : cornerHalfEdges) attribute.indices.push_back(valueOf[h]);
  return attribute;
}

template <class T>
const std::vector<T>* findAttribute(const AttributeMap<T>& map, const char* name, size_t expectedSize,
                                    const char* perWhat) {
  auto it = map.find(name);
  if (it == map.end() || it->second.empty()) return nullptr;
  if (it->second.size() != expectedSize)
    throw RuntimeError(std::string("half-edge mesh attribute \"") + name + "\" has " +
                       std::to_string(it->second.size()) + " values; expected one per " + perWhat + " (" +
                       std::to_string(expectedSize) + ")");
  return &it->second;
}

}  // namespace

std::string MeshValidation::summary() const {
  std::vector<std::string> parts;
  if (degenerateFaces) parts.push_back(counted(degenerateFaces, "degenerate face", "degenerate faces", " dropped"));
  if (isolatedVertices) parts.push_back(counted(isolatedVertices, "isolated vertex", "isolated vertices", " dropped"));
  if (nonManifoldEdges)
    parts.push_back(counted(nonManifoldEdges, "non-manifold edge", "non-manifold edges", " (not repairable)"));
  if (nonManifoldVertices)
    parts.push_back(counted(nonManifoldVertices, "non-manifold vertex", "non-manifold vertices", " split"));
  if (flippedFaces) parts.push_back(counted(flippedFaces, "face", "faces", " flipped to a consistent orientation"));
  if (boundaryEdges) parts.push_back(counted(boundaryEdges, "boundary edge", "boundary edges", ""));
  if (boundaryLoops) parts.push_back(counted(boundaryLoops, "boundary loop", "boundary loops", ""));
  if (!orientable) parts.push_back("not orientable");
  if (parts.empty()) return "no defects";
  std::string line = parts[0];
  for (size_t i = 1; i < parts.size(); ++i) line += ", " + parts[i];
  return line;
}

MeshValidation HalfEdgeMesh::validate(const PolygonMesh& mesh) { return analyze(mesh).validation; }

HalfEdgeMesh HalfEdgeMesh::fromPolygons(const PolygonMesh& input, const std::string& source,
                                        MeshValidation* validation) {
  checkMeshIndices(input, source);
  if (input.cornerCount() >= size_t(kNonManifold) / 2)
    throw InputError({source, 0, 0, ""},
                     std::to_string(input.cornerCount()) + " face corners are too many for 32-bit half-edge indices");
  Analysis a = analyze(input);
  if (validation) *validation = a.validation;
  const std::vector<uint32_t>& inputVertexOf = a.mesh().faceIndices;
  const CornerLayout& layout = *a.corners;
  if (a.firstNonManifoldEdge != kInvalid) {
    const Index c = a.firstNonManifoldEdge;
    throw InputError({source, 0, 0, edgeName(inputVertexOf[c], inputVertexOf[layout.next(c)])},
                     "shared by " + std::to_string(a.firstNonManifoldFaces) +
                         " faces; expected at most 2 (a non-manifold \"fin\" cannot be repaired)");
  }
  if (a.firstOrientationConflict != kInvalid) {
    const Index c = a.firstOrientationConflict;
    throw InputError({source, 0, 0, edgeName(inputVertexOf[c], inputVertexOf[layout.next(c)])},
                     "the surface is not orientable (like a Möbius strip): no choice of face windings makes "
                     "the faces on both sides of this edge agree");
  }

  HalfEdgeMesh out;
  const PolygonMesh& mesh = a.mesh();
  const size_t faces = mesh.faceCount(), corners = mesh.cornerCount(), vertices = a.vertexOrigin.size();
  out.positions_.resize(vertices);
  for (size_t v = 0; v < vertices; ++v) out.positions_[v] = mesh.positions[a.vertexOrigin[v]];

  // Interior half-edge start(f) + q points at corner q of the (possibly reversed) face, so the
  // half-edges of a face are contiguous and in the input's corner order. A flipped face keeps its
  // first corner and reverses the rest: its corner q is input corner (n − q) mod n, and the input's
  // corner edge k → k+1 becomes the half-edge pointing at that corner k, at (n − k) mod n.
  auto inputCorner = [&](Index h) {
    const Index f = layout.face(h);
    if (!a.flipped(f)) return h;
    const Index start = layout.start(f), n = layout.size(f);
    return start + (n - (h - start)) % n;
  };
  auto halfEdgeOfEdge = [&](Index c) {
    const Index f = layout.face(c), start = layout.start(f), n = layout.size(f), k = c - start;
    return start + (a.flipped(f) ? (n - k) % n : (k + 1) % n);
  };
  out.halfEdges_.resize(corners + a.validation.boundaryEdges);
  out.faceHalfEdge_.resize(faces);
  for (Index f = 0; f < faces; ++f) {
    const Index start = layout.start(f), n = layout.size(f);
    out.faceHalfEdge_[f] = start;
    for (Index q = 0; q < n; ++q) {
      HalfEdge& he = out.halfEdges_[start + q];
      he.target = a.cornerVertex[inputCorner(start + q)];
      he.next = start + (q + 1 == n ? 0 : q + 1);
      he.face = f;
    }
  }

  // Each vertex's first outgoing boundary half-edge, then its first outgoing half-edge of all.
  out.vertexHalfEdge_.assign(vertices, kInvalid);
  Index boundary = Index(corners);
  for (Index c = 0; c < corners; ++c) {
    const Index h = halfEdgeOfEdge(c), t = a.edgeTwin[c];
    if (t != kInvalid) {
      out.halfEdges_[h].twin = halfEdgeOfEdge(t);
      continue;
    }
    const Index from = a.cornerVertex[a.flipped(layout.face(c)) ? layout.next(c) : c];  // source of h
    const Index to = out.halfEdges_[h].target;
    HalfEdge& he = out.halfEdges_[boundary];
    he.twin = h;
    he.target = from;
    out.halfEdges_[h].twin = boundary;
    // Each split vertex has one fan, so at most one boundary half-edge leaves it.
    if (out.vertexHalfEdge_[to] != kInvalid)
      throw RuntimeError("half-edge mesh: vertex " + std::to_string(to) + " has two outgoing boundary half-edges");
    out.vertexHalfEdge_[to] = boundary;
    ++boundary;
  }
  for (size_t b = corners; b < out.halfEdges_.size(); ++b)
    out.halfEdges_[b].next = out.vertexHalfEdge_[out.halfEdges_[b].target];
  for (Index h = 0; h < corners; ++h) {
    Index& first = out.vertexHalfEdge_[out.halfEdges_[h].target];
    if (first == kInvalid) first = out.halfEdges_[h].next;
  }

  // Attributes. Boundary half-edges have no corner: their per-corner values stay default.
  const size_t halfEdges = out.halfEdges_.size();
  if (!mesh.normals.empty()) {
    if (mesh.normals.perCorner()) {
      std::vector<Vec3f>& normals = out.cornerVec3["normal"];
      normals.assign(halfEdges, Vec3f(0.0f));
      for (Index h = 0; h < corners; ++h) normals[h] = mesh.normals.values[mesh.normals.indices[inputCorner(h)]];
    } else {
      std::vector<Vec3f>& normals = out.vertexVec3["normal"];
      normals.resize(vertices);
      for (size_t v = 0; v < vertices; ++v) normals[v] = mesh.normals.values[a.vertexOrigin[v]];
    }
  }
  if (!mesh.uvs.empty()) {
    std::vector<Vec2f>& uvs = out.cornerVec2["uv"];
    uvs.assign(halfEdges, Vec2f());
    out.uvsPerVertex_ = !mesh.uvs.perCorner();
    for (Index h = 0; h < corners; ++h) {
      const Index c = inputCorner(h);
      uvs[h] = mesh.uvs.values[out.uvsPerVertex_ ? mesh.faceIndices[c] : mesh.uvs.indices[c]];
    }
  }
  if (!mesh.colors.empty()) {  // as normals: per corner or per vertex, as the input has them
    if (mesh.colors.perCorner()) {
      std::vector<Vec3f>& colors = out.cornerVec3["color"];
      colors.assign(halfEdges, Vec3f(0.0f));
      for (Index h = 0; h < corners; ++h) colors[h] = mesh.colors.values[mesh.colors.indices[inputCorner(h)]];
    } else {
      std::vector<Vec3f>& colors = out.vertexVec3["color"];
      colors.resize(vertices);
      for (size_t v = 0; v < vertices; ++v) colors[v] = mesh.colors.values[a.vertexOrigin[v]];
    }
  }
  out.faceMaterials = mesh.faceMaterials;
  out.materials = mesh.materials;
  return out;
}

PolygonMesh HalfEdgeMesh::toPolygons() const {
  PolygonMesh mesh;
  mesh.positions = positions_;
  std::vector<Index> cornerHalfEdges;
  cornerHalfEdges.reserve(halfEdges_.size());
  mesh.faceSizes.reserve(faceCount());
  for (Index f = 0; f < faceCount(); ++f) {
    const size_t before = cornerHalfEdges.size();
    forEachFaceHalfEdge(f, [&](Index h) { cornerHalfEdges.push_back(h); });
    mesh.faceSizes.push_back(uint32_t(cornerHalfEdges.size() - before));
  }
  mesh.faceIndices.reserve(cornerHalfEdges.size());
  for (Index h : cornerHalfEdges) mesh.faceIndices.push_back(target(h));

  if (const auto* normals = findAttribute(cornerVec3, "normal", halfEdgeCount(), "half-edge"))
    mesh.normals = cornerAttributeFrom(*this, *normals, cornerHalfEdges, false);
  else if (const auto* vertexNormals = findAttribute(vertexVec3, "normal", vertexCount(), "vertex"))
    mesh.normals.values = *vertexNormals;
  if (const auto* uvs = findAttribute(cornerVec2, "uv", halfEdgeCount(), "half-edge"))
    mesh.uvs = cornerAttributeFrom(*this, *uvs, cornerHalfEdges, uvsPerVertex_);
  if (const auto* colors = findAttribute(cornerVec3, "color", halfEdgeCount(), "half-edge"))
    mesh.colors = cornerAttributeFrom(*this, *colors, cornerHalfEdges, false);
  else if (const auto* vertexColors = findAttribute(vertexVec3, "color", vertexCount(), "vertex"))
    mesh.colors.values = *vertexColors;
  if (!faceMaterials.empty() && faceMaterials.size() != faceCount())
    throw RuntimeError("half-edge mesh has " + std::to_string(faceMaterials.size()) + " face materials for " +
                       std::to_string(faceCount()) + " faces");
  mesh.faceMaterials = faceMaterials;
  mesh.materials = materials;
  return mesh;
}

HalfEdgeMesh::Index HalfEdgeMesh::prev(Index h) const {
  Index p = h;
  while (halfEdges_[p].next != h) p = halfEdges_[p].next;
  return p;
}

bool HalfEdgeMesh::isBoundaryVertex(Index v) const {
  const Index h = vertexHalfEdge_[v];
  return h != kInvalid && isBoundary(h);
}

size_t HalfEdgeMesh::valence(Index v) const {
  size_t n = 0;
  forEachOutgoing(v, [&](Index) { ++n; });
  return n;
}

size_t HalfEdgeMesh::faceSize(Index f) const {
  size_t n = 0;
  forEachFaceHalfEdge(f, [&](Index) { ++n; });
  return n;
}

std::vector<std::vector<HalfEdgeMesh::Index>> HalfEdgeMesh::boundaryLoops() const {
  std::vector<std::vector<Index>> loops;
  std::vector<uint8_t> walked(halfEdges_.size(), 0);
  for (Index h = 0; h < halfEdges_.size(); ++h) {
    if (!isBoundary(h) || walked[h]) continue;
    std::vector<Index>& loop = loops.emplace_back();
    for (Index b = h; !walked[b]; b = halfEdges_[b].next) {
      walked[b] = 1;
      loop.push_back(b);
    }
  }
  return loops;
}

size_t HalfEdgeMesh::connectedComponents() const {
  DisjointSets components({}, faceCount());
  for (const HalfEdge& he : halfEdges_)
    if (he.face != kInvalid && !isBoundary(he.twin)) components.unite(he.face, halfEdges_[he.twin].face);
  size_t count = 0;
  for (Index f = 0; f < faceCount(); ++f) count += components.find(f) == f;
  return count;
}

long HalfEdgeMesh::eulerCharacteristic() const { return long(vertexCount()) - long(edgeCount()) + long(faceCount()); }

long HalfEdgeMesh::genus() const {
  return (2 * long(connectedComponents()) - eulerCharacteristic() - long(boundaryLoops().size())) / 2;
}

}  // namespace geri
