// The modified Butterfly scheme: Zorin, Schröder & Sweldens 1996, "Interpolating Subdivision for
// Meshes with Arbitrary Topology" (SIGGRAPH '96), with boundaries and creases as curves refined by
// the four-point scheme (Dyn, Levin & Gregory 1987, "A 4-point interpolatory subdivision scheme
// for curve design").
//
// Each level keeps every vertex where it is, adds one vertex per edge and splits each triangle
// (v0, v1, v2) into (v0, m01, m20), (v1, m12, m01), (v2, m20, m12), (m01, m12, m20), in that order,
// so orientation is kept and child face 4f + i belongs to parent face f.
//
// Edge rules. An edge is "sharp" when it is a boundary edge or an active crease. A vertex is
// smooth with fewer than two sharp edges (a dart counts as smooth), a crease vertex with exactly
// two (unless tagged as a corner), a corner otherwise; with BoundaryInterpolation::EdgeAndCorner
// a boundary vertex with a single face is a corner too. For an edge a–b:
// - sharp edge: the four-point rule along its curve, −1/16 a' + 9/16 a + 9/16 b − 1/16 b', where
//   a' continues the curve beyond a. A curve ends at corners and dart tips; next to an end the
//   quadratic end rule 3/8 a + 3/4 b − 1/8 b' is used (a at the end), and 1/2, 1/2 between two ends.
// - both ends smooth of valence 6: the 8-point butterfly, 1/2 (a, b), 1/8 (the two wings),
//   −1/16 (the four outer vertices).
// - one end smooth of valence 6, the other a crease vertex whose sector (the faces between its
//   two sharp edges on this edge's side) has 3 faces, i.e. a regular boundary vertex: the same
//   8-point stencil, with each outer vertex that lies across a sharp edge replaced by its mirror
//   image across that edge (x + y − w for edge x–y and wing w), which is what the lattice would put
//   there if the surface went on.
// - otherwise each end that is not smooth of valence 6 gives its own stencil and the two are
//   averaged (one end alone when the other is smooth of valence 6). A smooth end of valence n
//   uses the paper's extraordinary rule 3/4 a + Σ s_j v_j (v_0 = b, counter-clockwise):
//   n = 3: 5/12, −1/12, −1/12; n = 4: 3/8, 0, −1/8, 0; n ≥ 5: s_j = (1/4 + cos(2πj/n) + ½ cos(4πj/n)) / n.
//   A crease or corner end with k faces in its sector (neighbours n_0 … n_k, n_0 and n_k on the
//   sharp edges, b = n_i) reflects its half ring through itself into a full ring of valence
//   2k (the k − 1 missing neighbours become 2a − n_j) and applies the extraordinary rule of
//   valence 2k to it. The sector rules of Zorin's thesis could not be found in the references
//   available here; this reflection is an affine, linear-precision-preserving stand-in: it gives
//   the lattice's own points on a straight regular boundary (so the k = 3 rule reproduces linear
//   functions there) and reduces to the midpoint for k = 2.
// Every rule's weights sum to one, so the scheme commutes with affine maps.
//
// Creases (explicit ones, or from SubdivideOptions::creaseAngle, infinitely sharp) and tagged
// corners are active at level l (0-based) while their sharpness exceeds l, and for good at 10 and
// above: a fractional sharpness rounds up to whole levels (the scheme has no semi-sharp blend).
// UVs and vertex colours are interpolated linearly (midpoints) per face corner, so seams stay seams.
#include "subdivision/subdivide_internal.h"

#include "geri/core/error.h"
#include "geri/geometry/halfedge_mesh.h"
#include "geri/geometry/mesh_ops.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace geri {

namespace {

using Index = HalfEdgeMesh::Index;
constexpr Index kNone = HalfEdgeMesh::kInvalid;
constexpr int kMinLevels = 1, kMaxLevels = 8;
constexpr float kInfiniteSharpness = 10.0f;

SourceLocation at(const std::string& source, std::string element) { return {source, 0, 0, std::move(element)}; }

bool activeAt(float sharpness, int level) { return sharpness >= kInfiniteSharpness || sharpness > float(level); }

// An edge (by its two vertices) that is sharp while `sharpness` lasts. `explicitIndex` is the
// position in SubdivideOptions::creases, or -1 for one made by the crease angle (or a child).
struct SharpEdge {
  Index v0, v1;
  float sharpness;
  long explicitIndex;
};

struct Point {
  double x = 0, y = 0, z = 0;
};

enum class VertexKind : uint8_t { Smooth, Crease, Corner };

// The extraordinary-vertex weights s_0 … s_{n−1} of valence n (s_0 on the edge's other end).
class ValenceWeights {
 public:
  const std::vector<double>& operator()(size_t n) {
    if (n >= table_.size()) table_.resize(n + 1);
    std::vector<double>& s = table_[n];
    if (s.empty()) {
      if (n == 3) {
        s = {5.0 / 12.0, -1.0 / 12.0, -1.0 / 12.0};
      } else if (n == 4) {
        s = {3.0 / 8.0, 0.0, -1.0 / 8.0, 0.0};
      } else if (n >= 5) {
        s.resize(n);
        for (size_t j = 0; j < n; ++j) {
          const double angle = 2.0 * M_PI * double(j) / double(n);
          s[j] = (0.25 + std::cos(angle) + 0.5 * std::cos(2.0 * angle)) / double(n);
        }
      } else {
        // Valence 1 or 2 (a two-triangle "pillow"): no rule exists; the midpoint keeps the sum at one.
        s.assign(n, 0.0);
        s[0] = 0.25;
      }
    }
    return s;
  }

 private:
  std::vector<std::vector<double>> table_;
};

// One level's topology around the half-edge mesh: each vertex's outgoing half-edges in
// counter-clockwise order, which edges are sharp, and what kind each vertex is.
class LevelTopology {
 public:
  explicit LevelTopology(const HalfEdgeMesh& mesh) : mesh_(mesh) {
    const size_t vertices = mesh.vertexCount(), halfEdges = mesh.halfEdgeCount();
    ringStart_.resize(vertices + 1);
    ring_.reserve(halfEdges);
    slot_.assign(halfEdges, 0);
    for (Index v = 0; v < vertices; ++v) {
      ringStart_[v] = Index(ring_.size());
      mesh.forEachOutgoing(v, [&](Index h) {
        slot_[h] = Index(ring_.size()) - ringStart_[v];
        ring_.push_back(h);
      });
    }
    ringStart_[vertices] = Index(ring_.size());
    sharp_.assign(halfEdges, 0);
    for (Index h = 0; h < halfEdges; ++h) sharp_[h] = mesh.isBoundaryEdge(h);
  }

  const HalfEdgeMesh& mesh() const { return mesh_; }
  size_t valence(Index v) const { return ringStart_[v + 1] - ringStart_[v]; }
  Index ringAt(Index v, size_t i) const { return ring_[ringStart_[v] + i]; }
  Index slot(Index h) const { return slot_[h]; }
  bool sharp(Index h) const { return sharp_[h] != 0; }
  VertexKind kind(Index v) const { return kind_[v]; }
  size_t sharpCount(Index v) const { return sharpCount_[v]; }

  // The half-edge from a to b, or kNone.
  Index find(Index a, Index b) const {
    for (Index i = ringStart_[a]; i < ringStart_[a + 1]; ++i)
      if (mesh_.target(ring_[i]) == b) return ring_[i];
    return kNone;
  }
  void makeSharp(Index h) { sharp_[h] = sharp_[mesh_.twin(h)] = 1; }

  void classify(const std::vector<uint8_t>& cornerTag, bool boundaryCorners) {
    const size_t vertices = mesh_.vertexCount();
    kind_.assign(vertices, VertexKind::Smooth);
    sharpCount_.assign(vertices, 0);
    for (Index v = 0; v < vertices; ++v) {
      Index count = 0;
      for (Index i = ringStart_[v]; i < ringStart_[v + 1]; ++i) count += sharp_[ring_[i]];
      sharpCount_[v] = count;
      const bool singleFaceBoundary = boundaryCorners && valence(v) == 2 && mesh_.isBoundaryVertex(v);
      if (count < 2) kind_[v] = VertexKind::Smooth;
      else if (count == 2 && !cornerTag[v] && !singleFaceBoundary) kind_[v] = VertexKind::Crease;
      else kind_[v] = VertexKind::Corner;
    }
  }

  // For the non-sharp outgoing half-edge h of a crease or corner vertex: the ring positions of
  // the sharp edges that bound its sector, first (clockwise of h) and last.
  void sector(Index h, size_t& first, size_t& faces) const {
    const Index a = mesh_.source(h);
    const size_t n = valence(a), i = slot_[h];
    size_t back = 1;
    while (back < n && !sharp_[ringAt(a, (i + n - back) % n)]) ++back;
    size_t ahead = 1;
    while (ahead < n && !sharp_[ringAt(a, (i + ahead) % n)]) ++ahead;
    first = (i + n - back) % n;
    faces = back + ahead;
  }

 private:
  const HalfEdgeMesh& mesh_;
  std::vector<Index> ringStart_, ring_, slot_;
  std::vector<uint8_t> sharp_;
  std::vector<VertexKind> kind_;
  std::vector<Index> sharpCount_;
};

// The edge points of one level.
class EdgeRules {
 public:
  explicit EdgeRules(const LevelTopology& topology) : t_(topology), m_(topology.mesh()) {}

  Point edgePoint(Index h) {
    const Index tw = m_.twin(h), a = m_.source(h), b = m_.target(h);
    if (t_.sharp(h)) return curvePoint(h);
    const bool regularA = regularSmooth(a), regularB = regularSmooth(b);
    if (regularA && regularB) return eightPoint(h);
    if (regularB && regularCrease(h)) return eightPoint(h);
    if (regularA && regularCrease(tw)) return eightPoint(h);
    if (regularB) return oneSided(h);
    if (regularA) return oneSided(tw);
    const Point pa = oneSided(h), pb = oneSided(tw);
    return {0.5 * (pa.x + pb.x), 0.5 * (pa.y + pb.y), 0.5 * (pa.z + pb.z)};
  }

 private:
  bool regularSmooth(Index v) const { return t_.kind(v) == VertexKind::Smooth && t_.valence(v) == 6; }
  bool regularCrease(Index h) const {
    if (t_.kind(m_.source(h)) != VertexKind::Crease) return false;
    size_t first, faces;
    t_.sector(h, first, faces);
    return faces == 3;
  }

  // Accumulates Σ w (p − origin) in double, so the weight on the origin is implicit and the
  // weights add up to one exactly.
  struct Sum {
    Vec3f origin;
    double x = 0, y = 0, z = 0;
    void add(double w, const Vec3f& p) {
      x += w * (double(p.x) - double(origin.x));
      y += w * (double(p.y) - double(origin.y));
      z += w * (double(p.z) - double(origin.z));
    }
    Point point() const { return {double(origin.x) + x, double(origin.y) + y, double(origin.z) + z}; }
  };

  const Vec3f& pos(Index v) const { return m_.position(v); }

  // The far end of the other sharp edge of crease vertex v (whose sharp outgoing half-edge is h).
  Index curveContinuation(Index v, Index h) const {
    if (t_.kind(v) != VertexKind::Crease) return kNone;
    for (size_t i = 0; i < t_.valence(v); ++i) {
      const Index g = t_.ringAt(v, i);
      if (g != h && t_.sharp(g)) return m_.target(g);
    }
    return kNone;
  }

  Point curvePoint(Index h) const {
    const Index a = m_.source(h), b = m_.target(h);
    const Index beforeA = curveContinuation(a, h), afterB = curveContinuation(b, m_.twin(h));
    Sum s{pos(a)};
    if (beforeA != kNone && afterB != kNone) {
      s.add(9.0 / 16.0, pos(b));
      s.add(-1.0 / 16.0, pos(beforeA));
      s.add(-1.0 / 16.0, pos(afterB));
    } else if (afterB != kNone) {  // a ends the curve
      s.add(3.0 / 4.0, pos(b));
      s.add(-1.0 / 8.0, pos(afterB));
    } else if (beforeA != kNone) {  // b ends the curve
      s.add(3.0 / 8.0, pos(b));  // and 3/4 on a (implicit)
      s.add(-1.0 / 8.0, pos(beforeA));
    } else {
      s.add(0.5, pos(b));
    }
    return s.point();
  }

  // The 8-point butterfly on h = a→b. An outer vertex lying across a sharp edge at a crease
  // vertex is replaced by the wing's mirror image across that edge.
  Point eightPoint(Index h) const {
    const Index tw = m_.twin(h), a = m_.source(h), b = m_.target(h);
    const Index c = m_.target(m_.next(h)), d = m_.target(m_.next(tw));
    Sum s{pos(a)};
    s.add(0.5, pos(b));
    s.add(0.125, pos(c));
    s.add(0.125, pos(d));
    // Wing edges with the face vertex opposite them and the end of a–b they touch.
    const Index wingEdges[4] = {m_.next(h), m_.next(m_.next(h)), m_.next(tw), m_.next(m_.next(tw))};
    const Index opposite[4] = {a, b, b, a};
    const Index touching[4] = {b, a, a, b};
    for (int k = 0; k < 4; ++k) {
      const Index e = wingEdges[k];
      const bool mirror =
          (t_.sharp(e) && t_.kind(touching[k]) != VertexKind::Smooth) || m_.isBoundary(m_.twin(e));
      if (mirror) {
        s.add(-0.0625, pos(m_.source(e)));
        s.add(-0.0625, pos(m_.target(e)));
        s.add(0.0625, pos(opposite[k]));
      } else {
        s.add(-0.0625, pos(m_.target(m_.next(m_.twin(e)))));
      }
    }
    return s.point();
  }

  // The stencil of the end a = source(h) alone.
  Point oneSided(Index h) {
    const Index a = m_.source(h);
    const size_t n = t_.valence(a), i = t_.slot(h);
    Sum s{pos(a)};
    if (t_.kind(a) == VertexKind::Smooth) {
      const std::vector<double>& w = weights_(n);
      for (size_t j = 0; j < n; ++j) s.add(w[j], pos(m_.target(t_.ringAt(a, (i + j) % n))));
      return s.point();
    }
    // The sector n_0 … n_k reflected through a into a ring of valence 2k.
    size_t first, k;
    t_.sector(h, first, k);
    const size_t ring = 2 * k, b = (i + n - first) % n;
    const std::vector<double>& w = weights_(ring);
    for (size_t j = 0; j <= k; ++j) {
      const Vec3f& p = pos(m_.target(t_.ringAt(a, (first + j) % n)));
      double weight = w[(j + ring - b) % ring];
      if (j > 0 && j < k) weight -= w[(k + j + ring - b) % ring];  // its mirror image 2a − n_j
      s.add(weight, p);
    }
    return s.point();
  }

  const LevelTopology& t_;
  const HalfEdgeMesh& m_;
  ValenceWeights weights_;
};

// ---- Input checks ---------------------------------------------------------------------------

void checkInput(const PolygonMesh& mesh, const SubdivideOptions& options, const std::string& source) {
  if (options.levels < kMinLevels || options.levels > kMaxLevels)
    throw InputError(at(source, "levels"), "levels is " + std::to_string(options.levels) + "; expected " +
                                               std::to_string(kMinLevels) + " to " + std::to_string(kMaxLevels));
  if (options.limitNormals)
    throw InputError(at(source, "limit_normals"),
                     "limit normals are not available for butterfly subdivision (an interpolating scheme with "
                     "no closed-form limit); turn them off and let normals be recomputed");
  if (!std::isnan(options.creaseAngle) && !(options.creaseAngle >= 0.0f && options.creaseAngle <= 180.0f))
    throw InputError(at(source, "crease_angle"), "crease_angle is " + std::to_string(options.creaseAngle) +
                                                     " degrees; expected 0 to 180, or NaN for none");
  checkMeshIndices(mesh, source);
  for (size_t f = 0; f < mesh.faceCount(); ++f)
    if (mesh.faceSizes[f] != 3)
      throw InputError(at(source, "face " + std::to_string(f)),
                       "butterfly subdivision needs triangles, but face " + std::to_string(f) + " has " +
                           std::to_string(mesh.faceSizes[f]) + " corners; triangulate first or use catmull-clark");
  const double lastCorners = 3.0 * double(mesh.faceCount()) * std::ldexp(1.0, 2 * options.levels);
  if (lastCorners >= double(HalfEdgeMesh::kInvalid) / 2)
    throw InputError(at(source, "levels"), std::to_string(options.levels) + " levels would make " +
                                               std::to_string(uint64_t(lastCorners / 3)) +
                                               " faces, more than 32-bit indices allow; use fewer levels");
  const auto checkSharpness = [&](float sharpness, const SourceLocation& where) {
    if (!(sharpness >= 0.0f))
      throw InputError(where, "sharpness is " + std::to_string(sharpness) +
                                  "; expected a number >= 0 (0 smooth, 10 and above infinitely sharp)");
  };
  const auto checkVertex = [&](uint32_t v, const SourceLocation& where) {
    if (v >= mesh.positions.size())
      throw InputError(where, "vertex " + std::to_string(v) + " is out of range; the mesh has " +
                                  std::to_string(mesh.positions.size()) + " vertices");
  };
  for (size_t i = 0; i < options.creases.size(); ++i) {
    const Crease& c = options.creases[i];
    const SourceLocation where = at(source, "creases[" + std::to_string(i) + "]");
    checkVertex(c.v0, where);
    checkVertex(c.v1, where);
    if (c.v0 == c.v1)
      throw InputError(where, "both vertices are " + std::to_string(c.v0) + "; a crease needs an edge's two vertices");
    checkSharpness(c.sharpness, where);
  }
  for (size_t i = 0; i < options.corners.size(); ++i) {
    const SourceLocation where = at(source, "corners[" + std::to_string(i) + "]");
    checkVertex(options.corners[i].vertex, where);
    checkSharpness(options.corners[i].sharpness, where);
  }
}

// Unit normal of triangle face f, or zero when degenerate.
Vec3f faceNormal(const HalfEdgeMesh& mesh, Index f) {
  const Index h = mesh.faceHalfEdge(f);
  const Vec3f& p0 = mesh.position(mesh.source(h));
  const Vec3f n = cross(mesh.position(mesh.target(h)) - p0, mesh.position(mesh.target(mesh.next(h))) - p0);
  const float len = length(n);
  return len > 0.0f && std::isfinite(len) ? n / len : Vec3f(0.0f);
}

template <class T>
bool sameValue(const std::vector<T>& values, uint32_t i, uint32_t j) {
  return i == j || std::memcmp(&values[i], &values[j], sizeof(T)) == 0;
}

Vec2f midpoint(const Vec2f& a, const Vec2f& b) { return {0.5f * (a.x + b.x), 0.5f * (a.y + b.y)}; }
Vec3f midpoint(const Vec3f& a, const Vec3f& b) { return 0.5f * (a + b); }

// One level's linear split of a corner attribute (UVs, colours) over the 1-to-4 triangle split.
struct CornerSplit {
  const HalfEdgeMesh& mesh;
  const std::vector<Index>& cornerHalfEdge;  // the half-edge pointing at each face corner
  const std::vector<Index>& cornerOf;        // the reverse, filled when an attribute is per corner
  size_t faceCount;
  Index vertexCount;                          // after the split: old vertices, then one per edge
  const std::vector<Index>& edgeVertex;

  template <class T>
  void refine(const CornerAttribute<T>& current, CornerAttribute<T>& out) const {
    const size_t halfEdgeCount = mesh.halfEdgeCount();
    if (!current.empty() && !current.perCorner()) {
      out.values = current.values;
      out.values.resize(vertexCount);
      for (Index h = 0; h < halfEdgeCount; ++h)
        if (mesh.twin(h) > h)
          out.values[edgeVertex[h]] = midpoint(current.values[mesh.source(h)], current.values[mesh.target(h)]);
    } else if (current.perCorner()) {
      const std::vector<uint32_t>& valueOfCorner = current.indices;
      std::vector<T>& values = out.values;
      values = current.values;
      std::vector<uint32_t> sideValue(halfEdgeCount, kNone);
      // The value indices at the source and target of interior half-edge h, in h's face.
      const auto ends = [&](Index h, uint32_t& atSource, uint32_t& atTarget) {
        atSource = valueOfCorner[cornerOf[mesh.next(mesh.next(h))]];
        atTarget = valueOfCorner[cornerOf[h]];
      };
      for (Index h = 0; h < halfEdgeCount; ++h) {
        const Index tw = mesh.twin(h);
        if (tw < h && !mesh.isBoundary(tw)) continue;  // done from the twin
        if (mesh.isBoundary(h)) continue;              // its twin does it
        uint32_t s0, t0;
        ends(h, s0, t0);
        sideValue[h] = uint32_t(values.size());
        values.push_back(midpoint(values[s0], values[t0]));
        if (mesh.isBoundary(tw)) continue;
        uint32_t s1, t1;  // the twin runs the other way: its source is h's target
        ends(tw, s1, t1);
        if (sameValue(values, s0, t1) && sameValue(values, t0, s1)) {
          sideValue[tw] = sideValue[h];
        } else {
          sideValue[tw] = uint32_t(values.size());
          values.push_back(midpoint(values[s1], values[t1]));
        }
      }
      out.indices.resize(12 * faceCount);
      for (size_t f = 0; f < faceCount; ++f) {
        const uint32_t* t = valueOfCorner.data() + 3 * f;
        const uint32_t u01 = sideValue[cornerHalfEdge[3 * f + 1]], u12 = sideValue[cornerHalfEdge[3 * f + 2]],
                       u20 = sideValue[cornerHalfEdge[3 * f]];
        const uint32_t children[12] = {t[0], u01, u20, t[1], u12, u01, t[2], u20, u12, u01, u12, u20};
        std::copy(children, children + 12, out.indices.begin() + 12 * f);
      }
    }
  }
};

}  // namespace

PolygonMesh subdivideButterfly(const PolygonMesh& input, const SubdivideOptions& options, const std::string& source) {
  checkInput(input, options, source);
  requireModerateVertexDegree(input, "subdivide (butterfly)", source);

  // Level 0: the input's topology, with the half-edge mesh's repairs. When it repaired anything
  // the repaired polygons (whose faces and vertices match the half-edge mesh) are subdivided.
  MeshValidation validation;
  HalfEdgeMesh mesh = HalfEdgeMesh::fromPolygons(input, source, &validation);
  PolygonMesh current;
  if (validation.repaired()) {
    current = mesh.toPolygons();
  } else {
    current.positions = input.positions;
    current.faceSizes = input.faceSizes;
    current.faceIndices = input.faceIndices;
    current.uvs = input.uvs;
    current.colors = input.colors;
    current.faceMaterials = input.faceMaterials;
    current.materials = input.materials;
  }
  const bool renumbered = validation.isolatedVertices > 0 || validation.nonManifoldVertices > 0;
  if (renumbered && (!options.creases.empty() || !options.corners.empty()))
    throw InputError(at(source, ""), "the mesh needs repairs that renumber its vertices (" + validation.summary() +
                                         "), but creases and corners name vertices by number; repair the mesh "
                                         "first or drop the creases and corners");

  std::vector<SharpEdge> sharpEdges;
  for (size_t i = 0; i < options.creases.size(); ++i) {
    const Crease& c = options.creases[i];
    sharpEdges.push_back({c.v0, c.v1, c.sharpness, long(i)});
  }
  std::vector<CornerSharpness> corners = options.corners;

  PolygonMesh out;
  for (int level = 0; level < options.levels; ++level) {
    const size_t vertexCount = mesh.vertexCount(), faceCount = mesh.faceCount(), halfEdgeCount = mesh.halfEdgeCount();
    if (current.faceCount() != faceCount || current.positions.size() != vertexCount)
      throw RuntimeError(source + ": butterfly subdivision: the half-edge mesh does not match the polygons at level " +
                         std::to_string(level));

    // Which half-edge points at each face corner, and (for per-corner UVs) the reverse.
    const bool cornerUvs = current.uvs.perCorner() || current.colors.perCorner();
    std::vector<Index> cornerHalfEdge(3 * faceCount), cornerOf(cornerUvs ? halfEdgeCount : 0, kNone);
    for (Index f = 0; f < faceCount; ++f) {
      const Index* v = current.faceIndices.data() + 3 * f;
      Index h = mesh.faceHalfEdge(f);
      for (int k = 0; k < 3 && mesh.target(h) != v[0]; ++k) h = mesh.next(h);
      for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
        if (mesh.target(h) != v[k] || mesh.face(h) != f)
          throw RuntimeError(source + ": butterfly subdivision: face " + std::to_string(f) +
                             " of the half-edge mesh does not match the polygons");
        cornerHalfEdge[3 * f + k] = h;
        if (cornerUvs) cornerOf[h] = 3 * f + k;
      }
    }

    // Sharp edges: boundaries, active creases, and at level 0 the crease angle's.
    LevelTopology topology(mesh);
    std::vector<Index> sharpHalfEdge(sharpEdges.size(), kNone);
    std::vector<uint8_t> explicitEdge;
    if (level == 0) explicitEdge.assign(halfEdgeCount, 0);
    for (size_t i = 0; i < sharpEdges.size(); ++i) {
      const SharpEdge& e = sharpEdges[i];
      const Index h = topology.find(e.v0, e.v1);
      if (h == kNone) {
        if (e.explicitIndex >= 0)
          throw InputError(at(source, "creases[" + std::to_string(e.explicitIndex) + "]"),
                           "vertices " + std::to_string(e.v0) + " and " + std::to_string(e.v1) +
                               " are not joined by an edge of the mesh; a crease must name an existing edge");
        throw RuntimeError(source + ": butterfly subdivision lost crease edge " + std::to_string(e.v0) + "-" +
                           std::to_string(e.v1) + " at level " + std::to_string(level));
      }
      sharpHalfEdge[i] = h;
      if (level == 0) explicitEdge[h] = explicitEdge[mesh.twin(h)] = 1;
      if (activeAt(e.sharpness, level)) topology.makeSharp(h);
    }
    if (level == 0 && !std::isnan(options.creaseAngle)) {
      const float cosLimit = float(std::cos(double(options.creaseAngle) * M_PI / 180.0));
      std::vector<Vec3f> normals(faceCount);
      for (Index f = 0; f < faceCount; ++f) normals[f] = faceNormal(mesh, f);
      for (Index h = 0; h < halfEdgeCount; ++h) {
        const Index tw = mesh.twin(h);
        if (tw < h || mesh.isBoundaryEdge(h) || explicitEdge[h]) continue;
        const Vec3f &n0 = normals[mesh.face(h)], &n1 = normals[mesh.face(tw)];
        if (dot(n0, n0) > 0.0f && dot(n1, n1) > 0.0f && dot(n0, n1) < cosLimit) {
          sharpEdges.push_back({mesh.source(h), mesh.target(h), INFINITY, -1});
          sharpHalfEdge.push_back(h);
          topology.makeSharp(h);
        }
      }
    }
    std::vector<uint8_t> cornerTag(vertexCount, 0);
    for (const CornerSharpness& c : corners)
      if (activeAt(c.sharpness, level)) cornerTag[c.vertex] = 1;
    topology.classify(cornerTag, options.boundary == BoundaryInterpolation::EdgeAndCorner);
    if (level == 0)
      for (size_t i = 0; i < corners.size(); ++i)
        if (cornerTag[corners[i].vertex] && topology.sharpCount(corners[i].vertex) == 0)
          throw InputError(at(source, "corners[" + std::to_string(i) + "]"),
                           "vertex " + std::to_string(corners[i].vertex) +
                               " lies on no boundary or crease; butterfly subdivision keeps every vertex already, "
                               "and a corner only ends the boundary or crease curves through it");

    // One new vertex per edge, numbered after the old ones in half-edge order.
    std::vector<Index> edgeVertex(halfEdgeCount, kNone);
    Index next = Index(vertexCount);
    for (Index h = 0; h < halfEdgeCount; ++h)
      if (mesh.twin(h) > h) edgeVertex[h] = edgeVertex[mesh.twin(h)] = next++;

    out = PolygonMesh{};
    out.positions.resize(next);
    std::copy(mesh.positions().begin(), mesh.positions().end(), out.positions.begin());
    {
      EdgeRules rules(topology);
      for (Index h = 0; h < halfEdgeCount; ++h)
        if (mesh.twin(h) > h) {
          const Point p = rules.edgePoint(h);
          out.positions[edgeVertex[h]] = Vec3f(float(p.x), float(p.y), float(p.z));
        }
    }

    out.faceSizes.assign(4 * faceCount, 3);
    out.faceIndices.resize(12 * faceCount);
    for (size_t f = 0; f < faceCount; ++f) {
      const Index* v = current.faceIndices.data() + 3 * f;
      const Index m01 = edgeVertex[cornerHalfEdge[3 * f + 1]], m12 = edgeVertex[cornerHalfEdge[3 * f + 2]],
                  m20 = edgeVertex[cornerHalfEdge[3 * f]];
      const Index children[12] = {v[0], m01, m20, v[1], m12, m01, v[2], m20, m12, m01, m12, m20};
      std::copy(children, children + 12, out.faceIndices.begin() + 12 * f);
    }

    // UVs and colours: per vertex they stay per vertex (midpoints per edge); per corner each side
    // of an edge gets the midpoint of its own corners' values, shared when both sides agree.
    const CornerSplit split{mesh, cornerHalfEdge, cornerOf, faceCount, next, edgeVertex};
    split.refine(current.uvs, out.uvs);
    split.refine(current.colors, out.colors);

    if (!current.faceMaterials.empty()) {
      out.faceMaterials.resize(4 * faceCount);
      for (size_t f = 0; f < faceCount; ++f)
        std::fill_n(out.faceMaterials.begin() + 4 * f, 4, current.faceMaterials[f]);
    }
    out.materials = current.materials;

    if (level + 1 == options.levels) break;

    // The next level's creases are the halves of this level's that stay active.
    std::vector<SharpEdge> childEdges;
    for (size_t i = 0; i < sharpEdges.size(); ++i) {
      const SharpEdge& e = sharpEdges[i];
      if (!activeAt(e.sharpness, level + 1)) continue;
      const Index middle = edgeVertex[sharpHalfEdge[i]];
      childEdges.push_back({e.v0, middle, e.sharpness, -1});
      childEdges.push_back({middle, e.v1, e.sharpness, -1});
    }
    sharpEdges = std::move(childEdges);

    // The next level's topology. The subdivided mesh is as valid as its parent, so nothing is
    // repaired; the positions and faces are all the half-edge mesh needs.
    current = std::move(out);
    CornerAttribute<Vec2f> uvs = std::move(current.uvs);
    CornerAttribute<Vec3f> colors = std::move(current.colors);
    current.uvs.clear();
    current.colors.clear();
    mesh = HalfEdgeMesh::fromPolygons(current, source, &validation);
    current.uvs = std::move(uvs);
    current.colors = std::move(colors);
    if (validation.repaired())
      throw RuntimeError(source + ": butterfly subdivision produced a mesh that needed repairs at level " +
                         std::to_string(level + 1) + " (" + validation.summary() + ")");
  }
  return out;
}

}  // namespace geri
