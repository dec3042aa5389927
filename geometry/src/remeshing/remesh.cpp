// Isotropic remeshing (Botsch & Kobbelt 2004, "A Remeshing Approach to Multiresolution
// Modeling", section 4): each iteration splits edges longer than 4/3·L at their midpoints,
// collapses edges shorter than 4/5·L unless that makes an edge longer than 4/3·L, flips edges
// where that brings the four vertices' valences closer to 6 (4 on boundaries), then, beside
// creases, flips edges of triangles with an angle below 35° where that raises the pair's
// smallest angle (the max-min-angle criterion of Delaunay triangulations, Lawson 1977; without
// it thin triangles stayed between nearby creases, where collapses are refused), and relaxes
// every vertex toward the centroid of its neighbours within its tangent plane, then projects it
// back onto the input surface (nearest point, through a BVH built once over the input's
// triangles). The angle flips run once more after the last relaxation.
//
// Features are the input's boundary edges and, with keep_features, its creases (dihedral angle
// above feature_angle). Feature edges are split but never flipped, and never collapsed except
// along the feature line; vertices where the feature graph does not run through as one line
// (ends, junctions of three or more feature edges) are corners and stay fixed; vertices on a
// feature line relax only along it and are projected onto the input's feature edges (a second
// BVH over those edges as degenerate triangles). So creases stay sharp and boundary loops keep
// their count.
//
// The mesh lives in flat arrays: half-edges in twin pairs (twin = h ^ 1, edge = h / 2), next and
// prev per half-edge, one outgoing half-edge per vertex (the boundary one on the boundary), one
// half-edge per face. Split, collapse and flip rewrite these in place (deleted elements are
// flagged and dropped on output); the link condition's one-ring marks use a stamp array, so no
// operation allocates. Topology passes run sequentially in edge order; relaxation and projection
// compute every new position from the old ones (Jacobi) in parallel, so the result does not
// depend on the thread count.
#include "geri/geometry/remesh.h"

#include "geri/core/error.h"
#include "geri/geometry/halfedge_mesh.h"

#include "common/vec3d.h"
#include "spatial/triangle_bvh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

namespace geri {

namespace {

using detail::Vec3d;
using detail::TriangleBvh;

constexpr uint32_t kNone = 0xFFFFFFFFu;
// The most faces a remesh may produce (as subdivision's limit: about 6 GiB downstream).
constexpr double kMaxFaces = double(size_t(1) << 25);
// Relaxation and projection steps per iteration. One step moves a vertex to its neighbours'
// centroid; a second lets the neighbourhood settle after the topology changes.
constexpr int kRelaxationSteps = 2;

inline Vec3d toDouble(const Vec3f& v) { return {v.x, v.y, v.z}; }
inline double length2(const Vec3d& a) { return dot(a, a); }
// 4√3·area / Σ edge²: 1 for an equilateral triangle, 0 for a degenerate one.
inline double quality(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const double sum = length2(b - a) + length2(c - b) + length2(a - c);
  return sum > 0 ? 2 * std::sqrt(3.0) * length(cross(b - a, c - a)) / sum : 0;
}
// Collapses and flips do not make triangles of lower quality than this (unless already there).
constexpr double kMinQuality = 0.2;
// The smallest interior angle of triangle (a, b, c), in radians: the one opposite the shortest edge.
inline double minAngle(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const double ab = length2(b - a), bc = length2(c - b), ca = length2(a - c);
  // The corner opposite the shortest edge, and its two edges.
  const Vec3d& p = bc <= ab && bc <= ca ? a : ca <= ab ? b : c;
  const Vec3d& q = &p == &a ? b : &p == &b ? c : a;
  const Vec3d& r = &p == &a ? c : &p == &b ? a : b;
  const Vec3d u = q - p, v = r - p;
  return std::atan2(length(cross(u, v)), dot(u, v));
}
// Angle flips act on triangles with an angle below this (radians; 35°): elsewhere the valence
// flips' connectivity is left as it is.
constexpr double kSmallAngle = 35 * M_PI / 180;
// An angle flip must raise the pair's smallest angle by at least this (radians), so that flips
// cannot cycle on rounding.
constexpr double kAngleGain = 1e-3;
// An angle flip may put the new edge's midpoint this far from the input (in units of L) even
// where the old edge's lay closer.
constexpr double kFlipOffset = 0.01;
// Two faces whose normals differ by less than this (cosine of 5°) count as flat for a flip.
const double kFlatCos = std::cos(5 * M_PI / 180);
// Below this quality a face counts as degenerate (its corners collinear up to rounding).
constexpr double kDegenerateQuality = 1e-6;

enum VertexFlag : uint8_t { kFeatureVertex = 1, kCornerVertex = 2, kDeletedVertex = 4 };
enum EdgeFlag : uint8_t { kFeatureEdge = 1, kDeletedEdge = 2 };

class Remesher {
 public:
  Remesher(const PolygonMesh& triangles, const RemeshOptions& options, RemeshStats& stats);
  void run(double targetLength);
  PolygonMesh output() const;

 private:
  // Topology.
  uint32_t twin(uint32_t h) const { return h ^ 1u; }
  uint32_t from(uint32_t h) const { return to_[h ^ 1u]; }
  bool boundaryHalfEdge(uint32_t h) const { return face_[h] == kNone; }
  void link(uint32_t a, uint32_t b) { next_[a] = b, prev_[b] = a; }
  bool featureEdge(uint32_t h) const { return edgeFlags_[h >> 1] & kFeatureEdge; }
  void adjustOutgoing(uint32_t v);
  uint32_t countValence(uint32_t v) const;
  bool boundaryVertex(uint32_t v) const { return boundaryHalfEdge(vertexHe_[v]); }
  uint32_t targetValence(uint32_t v) const { return boundaryVertex(v) ? 4 : 6; }
  double edgeLength2(uint32_t e) const { return length2(pos_[to_[2 * e]] - pos_[to_[2 * e + 1]]); }
  uint32_t newVertex(const Vec3d& p, uint8_t flags);
  uint32_t newEdge(uint8_t flags);
  uint32_t newFace();

  // Operations.
  void split(uint32_t e);
  bool collapseAllowed(uint32_t h);       // topology (link condition) and feature rules
  bool fanKeepsShape(uint32_t center, uint32_t other, const Vec3d& q, double hi2) const;
  bool collapseKeepsShape(uint32_t h, const Vec3d& q, double hi2) const;  // no long edge, no folded face
  Vec3d collapsePosition(uint32_t h) const;
  void collapse(uint32_t h, const Vec3d& q);
  void removeEdge(uint32_t h);
  void removeLoop(uint32_t h);
  bool flipLegal(uint32_t e) const;  // no feature, no doubled edge, no face turned over
  bool flipImproves(uint32_t e) const;
  bool flipRaisesMinAngle(uint32_t e, double lo2, double hi2) const;
  void flip(uint32_t e);

  // Passes.
  bool besideDegenerateFace(uint32_t e) const;
  void splitLongEdges(double hi2);
  void collapseShortEdges(double lo2, double hi2);
  void flipEdges();
  void flipSmallAngles(double lo2, double hi2);
  void relax();
  Vec3d relaxedPosition(uint32_t v) const;

  const RemeshOptions& options_;
  RemeshStats& stats_;

  std::vector<uint32_t> next_, prev_, to_, face_;  // per half-edge
  std::vector<uint8_t> edgeFlags_;
  std::vector<Vec3d> pos_;
  std::vector<uint32_t> vertexHe_, valence_, mark_;
  std::vector<uint8_t> vertexFlags_;
  std::vector<uint32_t> faceHe_;
  uint32_t stamp_ = 0;
  std::vector<Vec3d> relaxed_;  // scratch of relax(), kept between iterations

  std::vector<Vec3f> inputPositions_;
  std::unique_ptr<TriangleBvh> surface_;   // the input triangles
  std::unique_ptr<TriangleBvh> features_;  // the input's feature edges as (a, b, b)
};

Remesher::Remesher(const PolygonMesh& mesh, const RemeshOptions& options, RemeshStats& stats)
    : options_(options), stats_(stats) {
  // Fan-triangulate (prepareMesh's validation has run: faces are simple, oriented, manifold).
  std::vector<uint32_t> tri;
  tri.reserve(mesh.cornerCount() * 3);
  for (size_t f = 0, c = 0; f < mesh.faceCount(); c += mesh.faceSizes[f], ++f)
    for (uint32_t k = 1; k + 1 < mesh.faceSizes[f]; ++k)
      tri.insert(tri.end(), {mesh.faceIndices[c], mesh.faceIndices[c + k], mesh.faceIndices[c + k + 1]});
  const size_t faces = tri.size() / 3;
  stats_.facesIn = faces;
  inputPositions_ = mesh.positions;
  pos_.resize(mesh.positions.size());
  for (size_t v = 0; v < pos_.size(); ++v) pos_[v] = toDouble(mesh.positions[v]);

  // Pair the corners' directed edges by their undirected key (sorted, so edge numbering is fixed).
  std::vector<std::pair<uint64_t, uint32_t>> keyed(tri.size());
  for (uint32_t c = 0; c < tri.size(); ++c) {
    const uint32_t a = tri[c], b = tri[c % 3 == 2 ? c - 2 : c + 1];
    keyed[c] = {(uint64_t(std::min(a, b)) << 32) | std::max(a, b), c};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<uint32_t> cornerHe(tri.size());
  size_t edges = 0;
  for (size_t i = 0; i < keyed.size(); ++edges) {
    cornerHe[keyed[i].second] = uint32_t(2 * edges);
    if (i + 1 < keyed.size() && keyed[i + 1].first == keyed[i].first) {
      cornerHe[keyed[i + 1].second] = uint32_t(2 * edges + 1);
      i += 2;
    } else {
      i += 1;
    }
  }
  const size_t halfEdges = 2 * edges;
  next_.assign(halfEdges, kNone), prev_.assign(halfEdges, kNone);
  to_.assign(halfEdges, kNone), face_.assign(halfEdges, kNone);
  edgeFlags_.assign(edges, 0);
  faceHe_.resize(faces);
  vertexHe_.assign(pos_.size(), kNone);
  for (uint32_t c = 0; c < tri.size(); ++c) {
    const uint32_t h = cornerHe[c], f = c / 3;
    const uint32_t nextCorner = c % 3 == 2 ? c - 2 : c + 1;
    to_[h] = tri[nextCorner];
    face_[h] = f;
    link(h, cornerHe[nextCorner]);
    faceHe_[f] = h;
    vertexHe_[tri[c]] = h;
  }
  // Boundary half-edges: the unpaired twins, linked around their loops (a manifold vertex has at
  // most one outgoing boundary half-edge).
  std::vector<uint32_t> boundaryOut(pos_.size(), kNone);
  for (uint32_t h = 0; h < halfEdges; ++h)
    if (to_[h] == kNone) {
      to_[h] = to_[prev_[h ^ 1u]];  // the source of its twin
      boundaryOut[to_[h ^ 1u]] = h;
    }
  for (uint32_t h = 0; h < halfEdges; ++h)
    if (face_[h] == kNone) {
      link(h, boundaryOut[to_[h]]);
      vertexHe_[to_[h ^ 1u]] = h;
      edgeFlags_[h >> 1] |= kFeatureEdge;
    }

  // Creases: edges whose face normals differ by more than the feature angle.
  std::vector<Vec3d> faceNormal(faces);
  for (size_t f = 0; f < faces; ++f) {
    const Vec3d a = pos_[tri[3 * f]], b = pos_[tri[3 * f + 1]], c = pos_[tri[3 * f + 2]];
    faceNormal[f] = detail::normalizedOrZero(cross(b - a, c - a));
  }
  if (options_.keepFeatures) {
    const double cosLimit = std::cos(options_.featureAngle * M_PI / 180);
    for (size_t e = 0; e < edges; ++e) {
      const uint32_t f0 = face_[2 * e], f1 = face_[2 * e + 1];
      if (f0 != kNone && f1 != kNone && dot(faceNormal[f0], faceNormal[f1]) < cosLimit) edgeFlags_[e] |= kFeatureEdge;
    }
  }
  std::vector<uint32_t> featureCount(pos_.size(), 0);
  std::vector<uint32_t> featureSegments;
  for (size_t e = 0; e < edges; ++e)
    if (edgeFlags_[e] & kFeatureEdge) {
      const uint32_t a = to_[2 * e], b = to_[2 * e + 1];
      ++featureCount[a], ++featureCount[b];
      featureSegments.insert(featureSegments.end(), {a, b, b});
    }
  stats_.featureEdgesIn = featureSegments.size() / 3;
  vertexFlags_.assign(pos_.size(), 0);
  for (size_t v = 0; v < pos_.size(); ++v) {
    if (featureCount[v] > 0) vertexFlags_[v] |= kFeatureVertex;
    if (featureCount[v] > 0 && featureCount[v] != 2) vertexFlags_[v] |= kCornerVertex;
  }
  valence_.resize(pos_.size());
  for (uint32_t v = 0; v < pos_.size(); ++v) valence_[v] = countValence(v);
  mark_.assign(pos_.size(), 0);

  surface_ = std::make_unique<TriangleBvh>(inputPositions_, tri);
  if (!featureSegments.empty()) features_ = std::make_unique<TriangleBvh>(inputPositions_, featureSegments);
}

uint32_t Remesher::countValence(uint32_t v) const {
  uint32_t n = 0;
  const uint32_t first = vertexHe_[v];
  uint32_t h = first;
  do {
    ++n;
    h = next_[h ^ 1u];
  } while (h != first);
  return n;
}

void Remesher::adjustOutgoing(uint32_t v) {
  const uint32_t first = vertexHe_[v];
  uint32_t h = first;
  do {
    if (face_[h] == kNone) {
      vertexHe_[v] = h;
      return;
    }
    h = next_[h ^ 1u];
  } while (h != first);
}

uint32_t Remesher::newVertex(const Vec3d& p, uint8_t flags) {
  pos_.push_back(p);
  vertexHe_.push_back(kNone);
  valence_.push_back(0);
  mark_.push_back(0);
  vertexFlags_.push_back(flags);
  return uint32_t(pos_.size() - 1);
}

uint32_t Remesher::newEdge(uint8_t flags) {
  for (auto* a : {&next_, &prev_, &to_, &face_}) a->insert(a->end(), {kNone, kNone});
  edgeFlags_.push_back(flags);
  return uint32_t(next_.size() - 2);
}

uint32_t Remesher::newFace() {
  faceHe_.push_back(kNone);
  return uint32_t(faceHe_.size() - 1);
}

// Edge a→b (h) with faces (a, b, c) and (b, a, d) becomes a→v, v→b with faces (a, v, c),
// (v, b, c), (v, a, d), (b, v, d); a missing face (boundary side) stays missing.
void Remesher::split(uint32_t e) {
  const uint32_t h = 2 * e, o = h + 1;
  const uint32_t a = to_[o], b = to_[h];
  const bool feature = edgeFlags_[e] & kFeatureEdge;
  const uint32_t v = newVertex((pos_[a] + pos_[b]) * 0.5, feature ? kFeatureVertex : 0);
  const uint32_t t = newEdge(edgeFlags_[e] & kFeatureEdge);  // t: v→b, t^1: b→v
  const uint32_t hNext = next_[h], hPrev = prev_[h], oNext = next_[o], oPrev = prev_[o];
  to_[h] = v, to_[t] = b, to_[t ^ 1u] = v;
  // o keeps its target a; it now starts at v.
  if (face_[h] != kNone) {
    const uint32_t f0 = face_[h], f2 = newFace();
    const uint32_t c = to_[hNext];
    const uint32_t s = newEdge(0);  // s: v→c in f0, s^1: c→v in f2
    to_[s] = c, to_[s ^ 1u] = v;
    link(h, s), link(s, hPrev), link(hPrev, h);
    face_[s] = f0, faceHe_[f0] = h;
    link(t, hNext), link(hNext, s ^ 1u), link(s ^ 1u, t);
    face_[t] = face_[hNext] = face_[s ^ 1u] = f2, faceHe_[f2] = t;
    ++valence_[c];
  } else {
    link(h, t), link(t, hNext);
  }
  if (face_[o] != kNone) {
    const uint32_t f1 = face_[o], f3 = newFace();
    const uint32_t d = to_[oNext];
    const uint32_t r = newEdge(0);  // r: d→v in f1, r^1: v→d in f3
    to_[r] = v, to_[r ^ 1u] = d;
    link(o, oNext), link(oNext, r), link(r, o);
    face_[r] = f1, faceHe_[f1] = o;
    link(t ^ 1u, r ^ 1u), link(r ^ 1u, oPrev), link(oPrev, t ^ 1u);
    face_[t ^ 1u] = face_[r ^ 1u] = face_[oPrev] = f3, faceHe_[f3] = t ^ 1u;
    ++valence_[d];
  } else {
    link(oPrev, t ^ 1u), link(t ^ 1u, o);
  }
  vertexHe_[v] = face_[h] == kNone ? t : face_[o] == kNone ? o : t;
  if (vertexHe_[b] == o) vertexHe_[b] = t ^ 1u;
  valence_[v] = (face_[h] == kNone || face_[o] == kNone) ? 3 : 4;
  ++stats_.splits;
}

// Whether collapsing h (removing its source into its target) keeps the mesh a manifold of the
// same topology, and respects the features.
bool Remesher::collapseAllowed(uint32_t h) {
  const uint32_t o = h ^ 1u;
  const uint32_t v0 = to_[o], v1 = to_[h];
  if (vertexFlags_[v0] & kCornerVertex) return false;
  const bool featureCollapse = featureEdge(h);
  if ((vertexFlags_[v0] & kFeatureVertex) && !featureCollapse) return false;
  uint32_t vl = kNone, vr = kNone;
  if (face_[h] != kNone) {
    const uint32_t h1 = next_[h], h2 = next_[h1];
    vl = to_[h1];
    if (face_[h1 ^ 1u] == kNone && face_[h2 ^ 1u] == kNone) return false;
    if (featureCollapse && featureEdge(h2)) return false;  // the crease would fold into c–v1
  } else if (next_[next_[next_[h]]] == h) {
    return false;  // a three-edge boundary loop would close up
  }
  if (face_[o] != kNone) {
    const uint32_t o1 = next_[o], o2 = next_[o1];
    vr = to_[o1];
    if (face_[o1 ^ 1u] == kNone && face_[o2 ^ 1u] == kNone) return false;
    if (featureCollapse && featureEdge(o1)) return false;
  } else if (next_[next_[next_[o]]] == o) {
    return false;
  }
  if (vl == vr) return false;
  // An interior edge between two boundary vertices would pinch the surface.
  if (boundaryVertex(v0) && boundaryVertex(v1) && face_[h] != kNone && face_[o] != kNone) return false;
  // Link condition: the one-rings of v0 and v1 share only vl and vr.
  ++stamp_;
  uint32_t g = vertexHe_[v0];
  const uint32_t first0 = g;
  do {
    mark_[to_[g]] = stamp_;
    g = next_[g ^ 1u];
  } while (g != first0);
  g = vertexHe_[v1];
  const uint32_t first1 = g;
  do {
    const uint32_t w = to_[g];
    if (mark_[w] == stamp_ && w != vl && w != vr) return false;
    g = next_[g ^ 1u];
  } while (g != first1);
  return true;
}

// After v0 and v1 merge at q: no edge there longer than hi, no face turned over, and no face of
// quality below kMinQuality made (unless it was already that bad).
bool Remesher::fanKeepsShape(uint32_t center, uint32_t other, const Vec3d& q, double hi2) const {
  const Vec3d p = pos_[center];
  const uint32_t first = vertexHe_[center];
  uint32_t g = first;
  do {
    const uint32_t x = to_[g];
    if (x != other && length2(pos_[x] - q) > hi2) return false;
    if (face_[g] != kNone) {
      const uint32_t y = to_[next_[g]];
      if (x != other && y != other) {
        const Vec3d before = cross(pos_[x] - p, pos_[y] - p), after = cross(pos_[x] - q, pos_[y] - q);
        // (A face already degenerate may turn any way: collapsing it away is the repair.)
        const double turn = dot(before, after);
        if (turn < 0 || (turn == 0 && length2(before) > 0)) return false;
        const double newQuality = quality(q, pos_[x], pos_[y]);
        if (newQuality < kMinQuality && newQuality < quality(p, pos_[x], pos_[y])) return false;
      }
    }
    g = next_[g ^ 1u];
  } while (g != first);
  return true;
}

bool Remesher::collapseKeepsShape(uint32_t h, const Vec3d& q, double hi2) const {
  const uint32_t v0 = to_[h ^ 1u], v1 = to_[h];
  return fanKeepsShape(v0, v1, q, hi2) && fanKeepsShape(v1, v0, q, hi2);
}

// Where the merged vertex goes: the midpoint when both ends are free, else the kept end (a
// feature vertex stays on its line).
Vec3d Remesher::collapsePosition(uint32_t h) const {
  const uint32_t v0 = to_[h ^ 1u], v1 = to_[h];
  if ((vertexFlags_[v0] | vertexFlags_[v1]) & kFeatureVertex) return pos_[v1];
  return (pos_[v0] + pos_[v1]) * 0.5;
}

// Removes edge h (source v0 into target v1); its faces become two-edge loops for removeLoop.
void Remesher::removeEdge(uint32_t h) {
  const uint32_t o = h ^ 1u;
  const uint32_t hn = next_[h], hp = prev_[h], on = next_[o], op = prev_[o];
  const uint32_t fh = face_[h], fo = face_[o];
  const uint32_t v0 = to_[o], v1 = to_[h];
  const uint32_t first = vertexHe_[v0];
  uint32_t g = first;
  do {
    to_[g ^ 1u] = v1;
    g = next_[g ^ 1u];
  } while (g != first);
  link(hp, hn), link(op, on);
  if (fh != kNone) faceHe_[fh] = hn;
  if (fo != kNone) faceHe_[fo] = on;
  if (vertexHe_[v1] == o) vertexHe_[v1] = hn;
  adjustOutgoing(v1);
  vertexHe_[v0] = kNone;
  vertexFlags_[v0] |= kDeletedVertex;
  edgeFlags_[h >> 1] |= kDeletedEdge;
}

// h0 and next(h0) form a loop of two edges (a collapsed triangle): next(h0) takes the place of
// twin(h0) in the face beyond, and h0's edge and face go.
void Remesher::removeLoop(uint32_t h0) {
  const uint32_t h1 = next_[h0], o0 = h0 ^ 1u, o1 = h1 ^ 1u;
  const uint32_t v0 = to_[h0], v1 = to_[h1];
  const uint32_t fh = face_[h0], fo = face_[o0];
  const uint32_t on = next_[o0], op = prev_[o0];
  link(h1, on), link(op, h1);
  face_[h1] = fo;
  vertexHe_[v0] = h1;
  adjustOutgoing(v0);
  vertexHe_[v1] = o1;
  adjustOutgoing(v1);
  if (fo != kNone && faceHe_[fo] == o0) faceHe_[fo] = h1;
  if (fh != kNone) faceHe_[fh] = kNone;
  edgeFlags_[h1 >> 1] |= edgeFlags_[h0 >> 1] & kFeatureEdge;
  edgeFlags_[h0 >> 1] |= kDeletedEdge;
}

void Remesher::collapse(uint32_t h, const Vec3d& q) {
  const uint32_t o = h ^ 1u;
  const uint32_t v1 = to_[h];
  pos_[v1] = q;
  const uint32_t vl = face_[h] != kNone ? to_[next_[h]] : kNone, vr = face_[o] != kNone ? to_[next_[o]] : kNone;
  const uint32_t h1 = prev_[h], o1 = next_[o];
  removeEdge(h);
  if (next_[next_[h1]] == h1) removeLoop(h1);
  if (next_[next_[o1]] == o1) removeLoop(o1);
  valence_[v1] = countValence(v1);
  if (vl != kNone) valence_[vl] = countValence(vl);
  if (vr != kNone) valence_[vr] = countValence(vr);
  ++stats_.collapses;
}

bool Remesher::flipLegal(uint32_t e) const {
  if (edgeFlags_[e] & (kFeatureEdge | kDeletedEdge)) return false;
  const uint32_t h = 2 * e, o = h + 1;
  const uint32_t a = to_[o], b = to_[h], c = to_[next_[h]], d = to_[next_[o]];
  if (valence_[a] <= 3 || valence_[b] <= 3) return false;
  // The edge c–d must not exist already (it would be doubled).
  const uint32_t first = vertexHe_[c];
  uint32_t g = first;
  do {
    if (to_[g] == d) return false;
    g = next_[g ^ 1u];
  } while (g != first);
  // Both new faces (d, c, a) and (c, d, b) face the way the old pair did.
  const Vec3d pa = pos_[a], pb = pos_[b], pc = pos_[c], pd = pos_[d];
  const Vec3d old = cross(pb - pa, pc - pa) + cross(pa - pb, pd - pb);
  return dot(cross(pc - pd, pa - pd), old) > 0 && dot(cross(pd - pc, pb - pc), old) > 0;
}

bool Remesher::flipImproves(uint32_t e) const {
  if (edgeFlags_[e] & (kFeatureEdge | kDeletedEdge)) return false;
  const uint32_t h = 2 * e, o = h + 1;
  const uint32_t a = to_[o], b = to_[h], c = to_[next_[h]], d = to_[next_[o]];
  const int va = int(valence_[a]), vb = int(valence_[b]), vc = int(valence_[c]), vd = int(valence_[d]);
  const int ta = int(targetValence(a)), tb = int(targetValence(b)), tc = int(targetValence(c)),
            td = int(targetValence(d));
  auto sq = [](int x) { return x * x; };
  const int before = sq(va - ta) + sq(vb - tb) + sq(vc - tc) + sq(vd - td);
  const int after = sq(va - 1 - ta) + sq(vb - 1 - tb) + sq(vc + 1 - tc) + sq(vd + 1 - td);
  if (after >= before || !flipLegal(e)) return false;
  const Vec3d pa = pos_[a], pb = pos_[b], pc = pos_[c], pd = pos_[d];
  const double newQuality = std::min(quality(pd, pc, pa), quality(pc, pd, pb));
  return newQuality >= kMinQuality || newQuality >= std::min(quality(pa, pb, pc), quality(pb, pa, pd));
}

// Whether flipping e, beside a crease, raises the smallest angle of its two faces where one is
// below kSmallAngle, without bending the surface more (the new pair's dihedral angle no larger
// than the old, or below 5°), without moving it away from the input, and without a new edge
// longer than hi (unless the old was longer) or shorter than both lo and the four outer edges
// (the diagonal of a thin quad may be short, not shorter than its sides).
bool Remesher::flipRaisesMinAngle(uint32_t e, double lo2, double hi2) const {
  if (edgeFlags_[e] & (kFeatureEdge | kDeletedEdge)) return false;
  const uint32_t h = 2 * e, o = h + 1;
  const uint32_t a = to_[o], b = to_[h], c = to_[next_[h]], d = to_[next_[o]];
  // Away from the creases the valence flips' connectivity is kept (the small angles measured were
  // all beside creases, and flipping elsewhere too spread the edge lengths more); beside a
  // boundary too (on the zigzag cut of an opened bunny the flips took the result farther from
  // the input: Hausdorff 1.02 L became 1.40 L).
  if (!((vertexFlags_[a] | vertexFlags_[b] | vertexFlags_[c] | vertexFlags_[d]) & kFeatureVertex)) return false;
  if (boundaryVertex(a) || boundaryVertex(b) || boundaryVertex(c) || boundaryVertex(d)) return false;
  const Vec3d pa = pos_[a], pb = pos_[b], pc = pos_[c], pd = pos_[d];
  const double before = std::min(minAngle(pa, pb, pc), minAngle(pb, pa, pd));
  if (before >= kSmallAngle) return false;
  const double after = std::min(minAngle(pd, pc, pa), minAngle(pc, pd, pb));
  if (after < before + kAngleGain) return false;
  const double newLength2 = length2(pd - pc);
  if (newLength2 > std::max(hi2, length2(pb - pa))) return false;
  const double shortestSide2 = std::min({length2(pc - pa), length2(pc - pb), length2(pd - pa), length2(pd - pb)});
  if (newLength2 < std::min(lo2, shortestSide2)) return false;
  const Vec3d n0 = detail::normalizedOrZero(cross(pb - pa, pc - pa)), n1 = detail::normalizedOrZero(cross(pa - pb, pd - pb));
  const Vec3d m0 = detail::normalizedOrZero(cross(pc - pd, pa - pd)), m1 = detail::normalizedOrZero(cross(pd - pc, pb - pc));
  if (dot(m0, m1) < std::min(dot(n0, n1), kFlatCos)) return false;
  if (!flipLegal(e)) return false;
  // The new edge's midpoint no farther from the input surface than the old edge's, or than 1% of
  // L: the flip does not move the surface away from the input.
  const Vec3d oldMid = (pa + pb) * 0.5, newMid = (pc + pd) * 0.5;
  const double oldOffset2 = length2(surface_->nearest(oldMid).point - oldMid);
  const double newOffset2 = length2(surface_->nearest(newMid).point - newMid);
  return newOffset2 <= std::max(oldOffset2, kFlipOffset * kFlipOffset * lo2 / (0.8 * 0.8));
}

// Edge a→b with faces (a, b, c), (b, a, d) becomes d→c with faces (d, c, a), (c, d, b).
void Remesher::flip(uint32_t e) {
  const uint32_t a0 = 2 * e, b0 = a0 + 1;
  const uint32_t a1 = next_[a0], a2 = next_[a1], b1 = next_[b0], b2 = next_[b1];
  const uint32_t a = to_[b0], b = to_[a0], c = to_[a1], d = to_[b1];
  const uint32_t fa = face_[a0], fb = face_[b0];
  to_[a0] = c, to_[b0] = d;
  link(a0, a2), link(a2, b1), link(b1, a0);
  link(b0, b2), link(b2, a1), link(a1, b0);
  face_[a1] = fb, face_[b1] = fa;
  faceHe_[fa] = a0, faceHe_[fb] = b0;
  if (vertexHe_[b] == b0) vertexHe_[b] = a1;
  if (vertexHe_[a] == a0) vertexHe_[a] = b1;
  --valence_[a], --valence_[b], ++valence_[c], ++valence_[d];
  ++stats_.flips;
}

// A face of (nearly) collinear corners: splitting its edges makes more such faces whose new
// edges are as long as the old (each midpoint lies on the line to the opposite corner), without
// end. Collapses remove these faces instead.
bool Remesher::besideDegenerateFace(uint32_t e) const {
  for (const uint32_t h : {2 * e, 2 * e + 1}) {
    if (face_[h] == kNone) continue;
    if (quality(pos_[to_[prev_[h]]], pos_[to_[h]], pos_[to_[next_[h]]]) < kDegenerateQuality) return true;
  }
  return false;
}

void Remesher::splitLongEdges(double hi2) {
  for (uint32_t e = 0; e < edgeFlags_.size(); ++e)  // edges appended by a split are visited too
    if (!(edgeFlags_[e] & kDeletedEdge) && edgeLength2(e) > hi2 && !besideDegenerateFace(e)) split(e);
}

void Remesher::collapseShortEdges(double lo2, double hi2) {
  for (int pass = 0; pass < 4; ++pass) {
    const size_t before = stats_.collapses;
    for (uint32_t e = 0; e < edgeFlags_.size(); ++e) {
      if ((edgeFlags_[e] & kDeletedEdge) || edgeLength2(e) >= lo2) continue;
      uint32_t h0 = 2 * e, h1 = h0 + 1;  // h0 removes to_[h1], h1 removes to_[h0]
      bool ok0 = collapseAllowed(h0), ok1 = collapseAllowed(h1);
      // Both possible: keep the vertex of higher valence (its removal would need more flips).
      if (ok0 && ok1 && valence_[to_[h1]] > valence_[to_[h0]]) std::swap(h0, h1), std::swap(ok0, ok1);
      for (const uint32_t h : {h0, h1}) {
        if (!(h == h0 ? ok0 : ok1)) continue;
        const Vec3d q = collapsePosition(h);
        if (collapseKeepsShape(h, q, hi2)) {
          collapse(h, q);
          break;
        }
      }
    }
    if (stats_.collapses == before) break;
  }
}

void Remesher::flipSmallAngles(double lo2, double hi2) {
  for (int pass = 0; pass < 8; ++pass) {
    const size_t before = stats_.flips;
    for (uint32_t e = 0; e < edgeFlags_.size(); ++e)
      if (flipRaisesMinAngle(e, lo2, hi2)) flip(e);
    if (stats_.flips == before) break;
  }
}

void Remesher::flipEdges() {
  for (int pass = 0; pass < 4; ++pass) {
    const size_t before = stats_.flips;
    for (uint32_t e = 0; e < edgeFlags_.size(); ++e)
      if (flipImproves(e)) flip(e);
    if (stats_.flips == before) break;
  }
}

Vec3d Remesher::relaxedPosition(uint32_t v) const {
  const uint8_t flags = vertexFlags_[v];
  const Vec3d p = pos_[v];
  if (flags & kCornerVertex) return p;
  if (flags & kFeatureVertex) {
    // Along the feature line: toward the midpoint of the two feature neighbours, then onto the
    // input's feature edges.
    uint32_t ends[2], n = 0;
    const uint32_t first = vertexHe_[v];
    uint32_t g = first;
    do {
      if (featureEdge(g) && n < 2) ends[n] = to_[g];
      n += featureEdge(g);
      g = next_[g ^ 1u];
    } while (g != first);
    if (n != 2) return p;
    const Vec3d tangent = detail::normalizedOrZero(pos_[ends[1]] - pos_[ends[0]]);
    const Vec3d moved = p + tangent * dot((pos_[ends[0]] + pos_[ends[1]]) * 0.5 - p, tangent);
    const Vec3d projected = features_->nearest(moved).point;
    // The nearest input feature edge may lie on another feature line nearby: then stay put.
    const double reach2 = 0.25 * std::min(length2(pos_[ends[0]] - p), length2(pos_[ends[1]] - p));
    if (length2(projected - moved) > reach2) return p;
    // Nor may it land on a neighbour (a corner where another feature line ends, say): an edge of
    // length zero there could never be collapsed across the features.
    g = first;
    do {
      if (length2(projected - pos_[to_[g]]) < 0.25 * reach2) return p;
      g = next_[g ^ 1u];
    } while (g != first);
    return projected;
  }
  // Tangential relaxation: the neighbours' centroid, moved into the tangent plane (normal: the
  // area-weighted face normal), then onto the input surface.
  Vec3d sum{0, 0, 0}, normal{0, 0, 0};
  uint32_t n = 0;
  const uint32_t first = vertexHe_[v];
  uint32_t g = first;
  do {
    const uint32_t x = to_[g];
    sum = sum + pos_[x];
    ++n;
    if (face_[g] != kNone) normal = normal + cross(pos_[x] - p, pos_[to_[next_[g]]] - p);
    g = next_[g ^ 1u];
  } while (g != first);
  normal = detail::normalizedOrZero(normal);
  Vec3d u = sum * (1.0 / n) - p;
  u = u - normal * dot(u, normal);
  return surface_->nearest(p + u).point;
}

void Remesher::relax() {
  relaxed_.resize(pos_.size());
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(pos_.size()), 1024),
                    [&](const tbb::blocked_range<uint32_t>& r) {
                      for (uint32_t v = r.begin(); v < r.end(); ++v)
                        relaxed_[v] = (vertexFlags_[v] & kDeletedVertex) ? pos_[v] : relaxedPosition(v);
                    });
  pos_.swap(relaxed_);
}

void Remesher::run(double targetLength) {
  const double hi = 4.0 / 3.0 * targetLength, lo = 4.0 / 5.0 * targetLength;
  // Room for the expected result, so the passes rarely reallocate.
  const size_t expectedEdges = std::max(edgeFlags_.size(), size_t(3 * stats_.facesIn));
  for (auto* a : {&next_, &prev_, &to_, &face_}) a->reserve(4 * expectedEdges);
  edgeFlags_.reserve(2 * expectedEdges);
  for (int i = 0; i < options_.iterations; ++i) {
    splitLongEdges(hi * hi);
    collapseShortEdges(lo * lo, hi * hi);
    flipEdges();
    flipSmallAngles(lo * lo, hi * hi);
    for (int step = 0; step < kRelaxationSteps; ++step) relax();
  }
  // The last relaxation moved vertices after the last flips: its slivers are flipped away too.
  flipSmallAngles(lo * lo, hi * hi);
}

PolygonMesh Remesher::output() const {
  PolygonMesh out;
  std::vector<uint32_t> newIndex(pos_.size(), kNone);
  for (uint32_t v = 0; v < pos_.size(); ++v)
    if (!(vertexFlags_[v] & kDeletedVertex)) {
      newIndex[v] = uint32_t(out.positions.size());
      out.positions.push_back(detail::toVec3f(pos_[v]));
    }
  for (uint32_t f = 0; f < faceHe_.size(); ++f) {
    const uint32_t h = faceHe_[f];
    if (h == kNone) continue;
    out.faceSizes.push_back(3);
    out.faceIndices.insert(out.faceIndices.end(),
                           {newIndex[to_[prev_[h]]], newIndex[to_[h]], newIndex[to_[next_[h]]]});
  }
  return out;
}

}  // namespace

PolygonMesh remesh(const PolygonMesh& mesh, const RemeshOptions& options, const std::string& source,
                   RemeshStats* stats) {
  // The declared ranges (remesh.h), for callers that bypass the scene parser.
  forEachOption(options, [&](const OpOption& option, const auto& member) {
    using T = std::decay_t<decltype(member)>;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      const double value = double(member);
      const bool unset = std::isnan(value) || (std::string(option.key) == "target_faces" && value == 0);
      if (!unset && !option.accepts(value))
        throw InputError({source, 0, 0, option.key}, std::string(option.key) + " is out of range; expected " + option.rangeText());
    }
  });
  if (options.targetFaces > 0 && !std::isnan(options.edgeLength))
    throw InputError({source, 0, 0, "target_faces"}, "remesh takes \"edge_length\" or \"target_faces\", not both");
  // Validation (manifold, oriented) with the safe repairs; throws for what cannot be remeshed.
  MeshValidation validation;
  PolygonMesh prepared;
  try {
    prepared = HalfEdgeMesh::fromPolygons(mesh, source, &validation).toPolygons();
  } catch (const InputError& e) {
    throw InputError(e.where(), "cannot remesh: " + e.problem());
  }
  double area = 0;
  for (size_t f = 0, c = 0; f < prepared.faceCount(); c += prepared.faceSizes[f], ++f) {
    const Vec3d a = toDouble(prepared.positions[prepared.faceIndices[c]]);
    for (uint32_t k = 1; k + 1 < prepared.faceSizes[f]; ++k)
      area += 0.5 * length(cross(toDouble(prepared.positions[prepared.faceIndices[c + k]]) - a,
                                 toDouble(prepared.positions[prepared.faceIndices[c + k + 1]]) - a));
  }
  if (!(area > 0)) throw InputError({source, 0, 0, "remesh"}, "cannot remesh a mesh without faces of positive area");
  RemeshStats local;
  RemeshStats& s = stats ? *stats : local;
  s = RemeshStats{};
  Remesher remesher(prepared, options, s);
  // Equilateral triangles of side L have area √3/4·L²; without a target, the input's mean edge length.
  const double faceArea = std::sqrt(3.0) / 4;
  double targetLength = options.edgeLength;
  if (options.targetFaces > 0) {
    targetLength = std::sqrt(area / (faceArea * double(options.targetFaces)));
  } else if (std::isnan(targetLength)) {
    double sum = 0;
    size_t count = 0;
    for (size_t f = 0, c = 0; f < prepared.faceCount(); c += prepared.faceSizes[f], ++f)
      for (uint32_t k = 0; k < prepared.faceSizes[f]; ++k, ++count)
        sum += length(toDouble(prepared.positions[prepared.faceIndices[c + k]]) -
                      toDouble(prepared.positions[prepared.faceIndices[c + (k + 1) % prepared.faceSizes[f]]]));
    targetLength = sum / double(count);  // each interior edge counted twice, boundary edges once
  }
  const double expectedFaces = area / (faceArea * targetLength * targetLength);
  if (!(expectedFaces <= kMaxFaces))
    throw InputError({source, 0, 0, "edge_length"},
                     "an edge length of " + std::to_string(targetLength) + " would make about " +
                         std::to_string(size_t(std::min(expectedFaces, 1e18))) + " faces, more than the " +
                         std::to_string(size_t(kMaxFaces)) + " allowed");
  s.targetLength = targetLength;
  remesher.run(targetLength);
  PolygonMesh out = remesher.output();
  s.facesOut = out.faceCount();
  return out;
}

}  // namespace geri
