// Edge-collapse simplification of triangle meshes.
//   QEM:  Garland & Heckbert 1997, "Surface Simplification Using Quadric Error Metrics".
//   DDEM: Kim, Kim & Lee 2002, "Discrete Differential Error Metric for Surface Simplification".
//
// Design: an indexed triangle array with per-vertex incident-face lists (small vectors), one
// binary heap of edge collapses invalidated lazily by per-vertex version counters (and
// compacted when stale entries pile up), per-vertex feature-edge counts recomputed only
// around collapses touching a feature, and the
// legality checks (link condition, normal flips, triangle quality, boundary/seam rules) run
// when an entry is popped. When the heap runs dry before the target, it is refilled once per
// round from all remaining edges (entries refused earlier may have become legal).
//
// Units and normalisation (d = the input bounding-box diagonal):
//   * Face quadrics are weighted by area / (mean input face area), so that Q is dimensionless
//     per face, as in unweighted Garland–Heckbert, and its cost has units of length².
//   * Feature edges (boundaries, UV seams, material borders) add a constraint plane through the
//     edge, perpendicular to its face, weighted kFeatureWeight · ‖e‖² / (mean face area).
//   * DDEM: cost = Q(v) + 2 · tangentWeight · T + curvatureWeight · kCurvatureScale · d · C, with
//     T = Σ area′_f · ‖n_f − n′_f‖² over the surviving faces of the edge's cell (length²) and
//     C = Σ |C_i − C′_i| over the cell's vertices, C_i the curvature integrated over the vertex
//     area (length), so every term has units of length² and the weights are scale-free. The
//     curvature term is off by default (curvatureWeight = 0; see kCurvatureScale).
//   * Reported errors (SimplifyStats::maxCost, SimplifyOptions::maxError) are √cost / d.
#include "geri/geometry/simplify.h"

#include "geri/geometry/curvature.h"
#include "geri/geometry/mesh_ops.h"

#include "simplify_internal.h"

#include "geri/core/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <unordered_map>
#include <vector>

namespace geri {
namespace {

// Weight of the boundary / seam constraint planes relative to a face quadric.
constexpr double kFeatureWeight = 1000.0;
// A collapse is refused when a surviving face's unit normal turns so that dot(new, old) < this.
constexpr double kMinNormalDot = 0.2;
// Costs below this fraction of d² are rounding noise of the quadric sums and count as 0.
constexpr double kCostNoise = 1e-14;
// DDEM calibration. T (Σ area′·‖n − n′‖², length²) is on Q's scale by construction; 2 was the
// best of 0.1…10 on fandisk (Hausdorff at 700 / 325 faces 0.0013 / 0.0026, QEM 0.0017 / 0.0028–
// 0.0032 depending on tie order). C: the paper's area-normalised curvature grows like 1/edge
// length near a crease, and at the former default (1e-4·d³) it tripled fandisk's Hausdorff
// distance (0.0097 vs 0.0017); integrated over the vertex area (the form used now, scaled by d),
// every weight from 1 down to 1e-6 still made it worse at 325 faces than T alone (0.0033–0.0068),
// so its weight defaults to 0 (simplify.h) and it is not computed until asked for.
constexpr double kTangentScale = 2.0;
constexpr double kCurvatureScale = 1.0;
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

struct Vec3d {
  double x = 0, y = 0, z = 0;
};
inline Vec3d operator+(const Vec3d& a, const Vec3d& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3d operator-(const Vec3d& a, const Vec3d& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3d operator*(const Vec3d& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(const Vec3d& a, const Vec3d& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const Vec3d& a) { return std::sqrt(dot(a, a)); }
inline Vec3d lerp(const Vec3d& a, const Vec3d& b, double t) { return a * (1.0 - t) + b * t; }
inline Vec3d toDouble(const Vec3f& v) { return {v.x, v.y, v.z}; }

// Symmetric 4x4 quadric: cost(v) = vᵀAv + 2bᵀv + c.
struct Quadric {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;
  double b0 = 0, b1 = 0, b2 = 0, c = 0;

  // w · (n·v + d)², n unit.
  static Quadric plane(const Vec3d& n, double d, double w) {
    Quadric q;
    q.a00 = w * n.x * n.x, q.a01 = w * n.x * n.y, q.a02 = w * n.x * n.z;
    q.a11 = w * n.y * n.y, q.a12 = w * n.y * n.z, q.a22 = w * n.z * n.z;
    q.b0 = w * d * n.x, q.b1 = w * d * n.y, q.b2 = w * d * n.z;
    q.c = w * d * d;
    return q;
  }
  Quadric& operator+=(const Quadric& o) {
    a00 += o.a00, a01 += o.a01, a02 += o.a02, a11 += o.a11, a12 += o.a12, a22 += o.a22;
    b0 += o.b0, b1 += o.b1, b2 += o.b2, c += o.c;
    return *this;
  }
  double evaluate(const Vec3d& v) const {
    const double ax = a00 * v.x + a01 * v.y + a02 * v.z;
    const double ay = a01 * v.x + a11 * v.y + a12 * v.z;
    const double az = a02 * v.x + a12 * v.y + a22 * v.z;
    return v.x * ax + v.y * ay + v.z * az + 2.0 * (b0 * v.x + b1 * v.y + b2 * v.z) + c;
  }
  // v = −A⁻¹b when A is well conditioned: det(A) against (trace/3)³, i.e. the product of the
  // eigenvalues against that of their mean (scale-free; 1e-4 ≈ smallest/largest eigenvalue 2e-3).
  bool optimum(Vec3d& v) const {
    const double scale = (a00 + a11 + a22) / 3.0;
    if (!(scale > 0)) return false;
    const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
    const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
    const double det = a00 * c00 + a01 * c01 + a02 * c02;
    if (!(std::fabs(det) > 1e-4 * scale * scale * scale)) return false;
    const double inv = -1.0 / det;
    v = {inv * (c00 * b0 + c01 * b1 + c02 * b2), inv * (c01 * b0 + c11 * b1 + c12 * b2),
         inv * (c02 * b0 + c12 * b1 + c22 * b2)};
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  }
};

inline double triangleQuality(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const double area2 = length(cross(b - a, c - a));  // twice the area
  const Vec3d e0 = b - a, e1 = c - b, e2 = a - c;
  const double sum = dot(e0, e0) + dot(e1, e1) + dot(e2, e2);
  return sum > 0 ? 2.0 * std::sqrt(3.0) * area2 / sum : 0.0;
}

// atan2(‖a×b‖, a·b) needs neither normalisation nor clamping, and unlike acos stays accurate
// for nearly parallel vectors (the common case: neighbouring face normals).
inline double angleBetween(const Vec3d& a, const Vec3d& b) {
  return std::atan2(length(cross(a, b)), dot(a, b));
}

// A triangle of a vertex's fan: ids (after any virtual collapse) and positions.
struct FanTriangle {
  uint32_t id[3];
  Vec3d p[3];
};

// |κ1| + |κ2| at `center` from its fan (see simplify_internal.h); *vertexAreaOut, if given,
// receives the third of the fan's area the curvature is averaged over.
double fanCurvature(uint32_t center, const FanTriangle* fan, size_t count, double* vertexAreaOut = nullptr) {
  double angleSum = 0, area = 0;
  struct Spoke {
    uint32_t other;
    Vec3d normal;
    double length;
  };
  Spoke spokes[64];
  size_t spokeCount = 0;
  std::vector<Spoke> spokesHeap;
  const bool small = 2 * count <= 64;
  if (!small) spokesHeap.resize(2 * count);
  Spoke* sp = small ? spokes : spokesHeap.data();
  for (size_t i = 0; i < count; ++i) {
    const FanTriangle& t = fan[i];
    int k = t.id[0] == center ? 0 : (t.id[1] == center ? 1 : 2);
    const Vec3d& x = t.p[k];
    const Vec3d& y1 = t.p[(k + 1) % 3];
    const Vec3d& y2 = t.p[(k + 2) % 3];
    const Vec3d n = cross(y1 - x, y2 - x);
    area += 0.5 * length(n);
    angleSum += angleBetween(y1 - x, y2 - x);
    sp[spokeCount++] = {t.id[(k + 1) % 3], n, length(y1 - x)};
    sp[spokeCount++] = {t.id[(k + 2) % 3], n, length(y2 - x)};
  }
  double meanIntegral = 0;  // ∫|H| = ¼ Σ ‖e‖·|β|
  bool boundary = false;
  for (size_t i = 0; i < spokeCount; ++i) {
    size_t match = kNone, seen = 0;
    for (size_t j = 0; j < spokeCount; ++j) {
      if (j != i && sp[j].other == sp[i].other) match = j, ++seen;
    }
    if (seen != 1) {
      boundary = true;
      continue;
    }
    if (match < i) continue;  // each interior spoke once
    meanIntegral += 0.25 * sp[i].length * angleBetween(sp[i].normal, sp[match].normal);
  }
  const double vertexArea = area / 3.0;
  if (vertexAreaOut) *vertexAreaOut = vertexArea;
  return absolutePrincipalCurvatureSum(angleSum, boundary, meanIntegral, vertexArea);
}

// (|κ1| + |κ2|) · vertex area: the curvature integrated over the vertex's share of its fan.
double fanIntegralCurvature(uint32_t center, const FanTriangle* fan, size_t count) {
  double area = 0;
  const double curvature = fanCurvature(center, fan, count, &area);
  return curvature * area;
}

struct HeapEntry {
  double cost;
  uint32_t a, b;
  uint32_t versionA, versionB;
  bool operator<(const HeapEntry& o) const { return cost > o.cost; }  // min-heap with std::push_heap
};

// A chosen collapse: `remove` merges into `keep`, which moves to `position`; attributes become
// (1−t)·attr(remove) + t·attr(keep).
struct Collapse {
  bool legal = false;
  bool atKeep = false;  // position == keep's position (attributes of keep)
  bool featureCollapse = false;  // an endpoint lies on a boundary / seam / material border
  uint32_t remove = 0, keep = 0;
  Vec3d position;
  double t = 1.0;
  double cost = 0.0;
};

class Simplifier {
 public:
  Simplifier(const PolygonMesh& mesh, const SimplifyOptions& options, const std::string& source)
      : options_(options) {
    load(mesh, source);
  }

  PolygonMesh run(SimplifyStats& stats);

 private:
  void load(const PolygonMesh& mesh, const std::string& source);
  size_t edgeFaces(uint32_t a, uint32_t b, uint32_t* out) const;
  bool isFeatureEdge(uint32_t a, uint32_t b) const;
  int countFeatureEdges(uint32_t x);
  uint32_t cornerOf(uint32_t face, uint32_t vertex) const {
    const auto& t = tris_[face];
    return 3 * face + (t[0] == vertex ? 0 : (t[1] == vertex ? 1 : 2));
  }
  Collapse evaluate(uint32_t a, uint32_t b);
  double ddemTerms(const Collapse& c, const uint32_t* removedFaces, size_t removedCount);
  size_t gatherFan(uint32_t x, const Collapse* virt, const uint32_t* removedFaces, size_t removedCount);
  bool legal(const Collapse& c, SimplifyStats& stats);
  void apply(const Collapse& c);
  void pushEdgesAround(uint32_t v);
  void fillHeap();
  // Neither endpoint moved or vanished since the entry was pushed.
  bool current(const HeapEntry& e) const {
    return vertexAlive_[e.a] && vertexAlive_[e.b] && versions_[e.a] == e.versionA && versions_[e.b] == e.versionB;
  }
  void compactHeap();
  PolygonMesh output() const;
  // √(cost / Σ quadric weights) / d: the weighted RMS distance to the quadric's planes (plus the
  // DDEM terms), relative to the bounding-box diagonal.
  double relativeError(const Collapse& c) const {
    const Quadric& qa = quadrics_[c.remove];
    const Quadric& qb = quadrics_[c.keep];
    const double weight = qa.a00 + qa.a11 + qa.a22 + qb.a00 + qb.a11 + qb.a22;
    return weight > 0 ? std::sqrt(std::max(0.0, c.cost) / weight) / diagonal_ : 0.0;
  }

  SimplifyOptions options_;
  std::vector<Vec3d> positions_;
  std::vector<std::array<uint32_t, 3>> tris_;
  std::vector<bool> faceRemoved_;
  std::vector<int32_t> faceMaterials_;
  std::vector<std::vector<uint32_t>> vertexFaces_;
  std::vector<Quadric> quadrics_;
  std::vector<uint32_t> versions_;
  std::vector<bool> vertexAlive_;
  std::vector<uint8_t> featureCount_;
  std::vector<double> curvature_;  // DDEM: cached integral (|κ1|+|κ2|)·area per vertex
  std::vector<uint32_t> stamp_;
  uint32_t stampCounter_ = 0;
  std::vector<HeapEntry> heap_;
  size_t compactAt_ = 0;  // with 2 × faces, the heap size that triggers compactHeap()
  std::vector<FanTriangle> fan_;
  std::vector<uint32_t> ringScratch_;

  // Attributes.
  std::vector<Vec3f> vertexNormals_;   // per-vertex input normals, else empty
  std::vector<Vec2f> vertexUvs_;       // per-vertex input UVs, else empty
  std::vector<Vec2f> uvValues_;        // per-corner UV values (welded by value)
  std::vector<uint32_t> cornerUvs_;    // 3 per triangle, into uvValues_, or empty
  std::vector<MeshMaterial> materials_;

  size_t faceCount_ = 0, facesIn_ = 0;
  double diagonal_ = 1.0, faceWeight_ = 1.0;
  bool ddem_ = false;
  bool curvatureOn_ = false;     // DDEM with a non-zero curvature term
  double curvatureScale_ = 0.0;  // its weight, times d (integral curvature has units of length)
  size_t collapses_ = 0;
};

void Simplifier::load(const PolygonMesh& mesh, const std::string& source) {
  const size_t vertexCount = mesh.positions.size();
  facesIn_ = mesh.faceCount();
  size_t corner = 0;
  for (size_t f = 0; f < mesh.faceCount(); ++f) {
    if (mesh.faceSizes[f] != 3) {
      throw InputError({source, 0, 0, "face " + std::to_string(f)},
                       "simplify needs a triangle mesh; face " + std::to_string(f) + " has " +
                           std::to_string(mesh.faceSizes[f]) + " corners (triangulate first)");
    }
    for (int k = 0; k < 3; ++k) {
      if (mesh.faceIndices[corner + k] >= vertexCount) {
        throw InputError({source, 0, 0, "face " + std::to_string(f)}, "vertex index out of range");
      }
    }
    corner += 3;
  }
  positions_.resize(vertexCount);
  Vec3d lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (size_t i = 0; i < vertexCount; ++i) {
    positions_[i] = toDouble(mesh.positions[i]);
    lo = {std::min(lo.x, positions_[i].x), std::min(lo.y, positions_[i].y), std::min(lo.z, positions_[i].z)};
    hi = {std::max(hi.x, positions_[i].x), std::max(hi.y, positions_[i].y), std::max(hi.z, positions_[i].z)};
  }
  diagonal_ = vertexCount > 0 ? length(hi - lo) : 1.0;
  if (!(diagonal_ > 0)) diagonal_ = 1.0;

  const bool perCornerUv = mesh.uvs.perCorner();
  if (!mesh.uvs.empty() && !perCornerUv) vertexUvs_ = mesh.uvs.values;
  if (!mesh.normals.empty() && !mesh.normals.perCorner()) vertexNormals_ = mesh.normals.values;
  materials_ = mesh.materials;

  // Triangles; faces with a repeated vertex carry no area and are dropped.
  std::unordered_map<uint64_t, uint32_t> uvWeld;
  tris_.reserve(mesh.faceCount());
  for (size_t f = 0; f < mesh.faceCount(); ++f) {
    const uint32_t* idx = &mesh.faceIndices[3 * f];
    if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) continue;
    tris_.push_back({idx[0], idx[1], idx[2]});
    if (!mesh.faceMaterials.empty()) faceMaterials_.push_back(mesh.faceMaterials[f]);
    if (perCornerUv) {
      for (int k = 0; k < 3; ++k) {
        const Vec2f uv = mesh.uvs.values.at(mesh.uvs.indices.at(3 * f + k));
        uint32_t bx, by;
        std::memcpy(&bx, &uv.x, 4);
        std::memcpy(&by, &uv.y, 4);
        auto [it, inserted] = uvWeld.emplace((uint64_t(bx) << 32) | by, uint32_t(uvValues_.size()));
        if (inserted) uvValues_.push_back(uv);
        cornerUvs_.push_back(it->second);
      }
    }
  }
  faceCount_ = tris_.size();
  faceRemoved_.assign(tris_.size(), false);

  std::vector<uint32_t> valence(vertexCount, 0);
  for (const auto& t : tris_) ++valence[t[0]], ++valence[t[1]], ++valence[t[2]];
  vertexFaces_.resize(vertexCount);
  for (size_t v = 0; v < vertexCount; ++v) vertexFaces_[v].reserve(valence[v]);
  double totalArea = 0;
  for (uint32_t f = 0; f < tris_.size(); ++f) {
    for (uint32_t v : tris_[f]) vertexFaces_[v].push_back(f);
    const auto& t = tris_[f];
    totalArea += 0.5 * length(cross(positions_[t[1]] - positions_[t[0]], positions_[t[2]] - positions_[t[0]]));
  }
  const double meanArea = tris_.empty() ? 1.0 : totalArea / double(tris_.size());
  faceWeight_ = meanArea > 0 ? 1.0 / meanArea : 1.0;

  vertexAlive_.assign(vertexCount, false);
  for (size_t v = 0; v < vertexCount; ++v) vertexAlive_[v] = !vertexFaces_[v].empty();
  versions_.assign(vertexCount, 0);
  stamp_.assign(vertexCount, 0);

  // Quadrics: area-weighted face planes, plus constraint planes along feature edges.
  quadrics_.assign(vertexCount, Quadric{});
  for (uint32_t f = 0; f < tris_.size(); ++f) {
    const auto& t = tris_[f];
    const Vec3d p0 = positions_[t[0]], p1 = positions_[t[1]], p2 = positions_[t[2]];
    Vec3d n = cross(p1 - p0, p2 - p0);
    const double len = length(n);
    if (!(len > 0)) continue;
    n = n * (1.0 / len);
    const Quadric q = Quadric::plane(n, -dot(n, p0), 0.5 * len * faceWeight_);
    for (uint32_t v : t) quadrics_[v] += q;
  }
  featureCount_.assign(vertexCount, 0);
  for (uint32_t f = 0; f < tris_.size(); ++f) {
    const auto& t = tris_[f];
    const Vec3d p0 = positions_[t[0]], p1 = positions_[t[1]], p2 = positions_[t[2]];
    const Vec3d n = cross(p1 - p0, p2 - p0);
    if (!(length(n) > 0)) continue;
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      if (!isFeatureEdge(a, b)) continue;
      const Vec3d e = positions_[b] - positions_[a];
      Vec3d m = cross(e, n);
      const double ml = length(m);
      if (!(ml > 0)) continue;
      m = m * (1.0 / ml);
      const Quadric q = Quadric::plane(m, -dot(m, positions_[a]), kFeatureWeight * dot(e, e) * faceWeight_);
      quadrics_[a] += q;
      quadrics_[b] += q;
    }
  }
  for (uint32_t v = 0; v < vertexCount; ++v) {
    if (vertexAlive_[v]) featureCount_[v] = uint8_t(std::min(countFeatureEdges(v), 255));
  }

  ddem_ = options_.method == SimplifyMethod::Ddem;
  curvatureScale_ = kCurvatureScale * options_.curvatureWeight * diagonal_;
  curvatureOn_ = ddem_ && curvatureScale_ > 0;
  if (curvatureOn_) {
    curvature_.assign(vertexCount, 0.0);
    for (uint32_t v = 0; v < vertexCount; ++v) {
      if (!vertexAlive_[v]) continue;
      const size_t n = gatherFan(v, nullptr, nullptr, 0);
      curvature_[v] = fanIntegralCurvature(v, fan_.data(), n);
    }
  }
}

// The faces containing both a and b (up to 3 stored; the count is exact).
size_t Simplifier::edgeFaces(uint32_t a, uint32_t b, uint32_t* out) const {
  size_t n = 0;
  for (uint32_t f : vertexFaces_[a]) {
    const auto& t = tris_[f];
    if (t[0] == b || t[1] == b || t[2] == b) {
      if (n < 3) out[n] = f;
      ++n;
    }
  }
  return n;
}

// Boundary, non-manifold, UV seam or material border.
bool Simplifier::isFeatureEdge(uint32_t a, uint32_t b) const {
  uint32_t faces[3];
  const size_t n = edgeFaces(a, b, faces);
  if (n != 2) return true;
  if (!faceMaterials_.empty() && faceMaterials_[faces[0]] != faceMaterials_[faces[1]]) return true;
  if (!cornerUvs_.empty()) {
    if (cornerUvs_[cornerOf(faces[0], a)] != cornerUvs_[cornerOf(faces[1], a)]) return true;
    if (cornerUvs_[cornerOf(faces[0], b)] != cornerUvs_[cornerOf(faces[1], b)]) return true;
  }
  return false;
}

int Simplifier::countFeatureEdges(uint32_t x) {
  // Spokes (neighbour, face); an edge is a feature unless its neighbour appears in exactly two
  // faces that agree on material and UVs.
  uint32_t other[128], face[128];
  const size_t faces = vertexFaces_[x].size();
  if (2 * faces > 128) return 3;  // a hub this large stays put
  size_t n = 0;
  for (uint32_t f : vertexFaces_[x]) {
    const auto& t = tris_[f];
    const int k = t[0] == x ? 0 : (t[1] == x ? 1 : 2);
    other[n] = t[(k + 1) % 3], face[n++] = f;
    other[n] = t[(k + 2) % 3], face[n++] = f;
  }
  int count = 0;
  for (size_t i = 0; i < n; ++i) {
    size_t seen = 0, match = 0;
    for (size_t j = 0; j < n; ++j) {
      if (j != i && other[j] == other[i]) ++seen, match = j;
    }
    if (seen != 1) {
      bool first = true;  // count each neighbour once
      for (size_t j = 0; j < i; ++j) first &= other[j] != other[i];
      count += first;
      continue;
    }
    if (match < i) continue;
    const uint32_t f = face[i], g = face[match], y = other[i];
    bool feature = !faceMaterials_.empty() && faceMaterials_[f] != faceMaterials_[g];
    if (!cornerUvs_.empty()) {
      feature |= cornerUvs_[cornerOf(f, x)] != cornerUvs_[cornerOf(g, x)];
      feature |= cornerUvs_[cornerOf(f, y)] != cornerUvs_[cornerOf(g, y)];
    }
    count += feature;
  }
  return count;
}

// The fan of x into fan_, optionally after the virtual collapse `virt` (whose removed faces
// are given); x == virt->keep gathers the merged fan.
size_t Simplifier::gatherFan(uint32_t x, const Collapse* virt, const uint32_t* removedFaces, size_t removedCount) {
  size_t n = 0;
  auto addFaces = [&](uint32_t v) {
    for (uint32_t f : vertexFaces_[v]) {
      if (virt) {
        bool removed = false;
        for (size_t i = 0; i < removedCount; ++i) removed |= removedFaces[i] == f;
        if (removed) continue;  // also keeps the merged fan free of duplicates
      }
      if (n >= fan_.size()) fan_.resize(2 * n + 16);
      FanTriangle& t = fan_[n++];
      for (int k = 0; k < 3; ++k) {
        uint32_t id = tris_[f][k];
        if (virt && id == virt->remove) id = virt->keep;
        t.id[k] = id;
        t.p[k] = (virt && id == virt->keep) ? virt->position : positions_[id];
      }
    }
  };
  if (virt && x == virt->keep) {
    addFaces(virt->keep);
    addFaces(virt->remove);
  } else {
    addFaces(x);
  }
  return n;
}

// T and C of the DDEM for collapse c, already scaled to length² and weighted.
double Simplifier::ddemTerms(const Collapse& c, const uint32_t* removedFaces, size_t removedCount) {
  // T: how far the surviving faces of the edge's cell turn, Σ area′ · ‖n − n′‖² over them (units
  // of length², like Q). Comparing the cell's summed normals instead, as this used to, measures
  // nothing: the vector area of a disc depends only on its boundary, so it never changes in
  // an interior collapse.
  double tangent = 0;
  auto accumulate = [&](uint32_t v, bool skipShared) {
    for (uint32_t f : vertexFaces_[v]) {
      const auto& t = tris_[f];
      if (skipShared && (t[0] == c.remove || t[1] == c.remove || t[2] == c.remove)) continue;
      bool removed = false;
      for (size_t i = 0; i < removedCount; ++i) removed |= removedFaces[i] == f;
      if (removed) continue;
      Vec3d p[3], q[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = positions_[t[k]];
        q[k] = (t[k] == c.remove || t[k] == c.keep) ? c.position : p[k];
      }
      const Vec3d nOld = cross(p[1] - p[0], p[2] - p[0]), nNew = cross(q[1] - q[0], q[2] - q[0]);
      const double lo = length(nOld), ln = length(nNew);
      if (!(lo > 0) || !(ln > 0)) continue;
      const Vec3d turn = nOld * (1.0 / lo) - nNew * (1.0 / ln);
      tangent += 0.5 * ln * dot(turn, turn);
    }
  };
  accumulate(c.remove, false);
  accumulate(c.keep, true);

  // C: curvature change over the one-ring cell of the edge (the paper's Σ |C_i − C′_i|).
  double curvatureChange = 0;
  if (!curvatureOn_) return kTangentScale * options_.tangentWeight * tangent;
  const uint32_t s = ++stampCounter_;
  stamp_[c.remove] = s;
  stamp_[c.keep] = s;
  auto ring = [&](uint32_t v) {
    for (uint32_t f : vertexFaces_[v]) {
      for (uint32_t w : tris_[f]) {
        if (stamp_[w] == s) continue;
        stamp_[w] = s;
        const size_t n = gatherFan(w, &c, removedFaces, removedCount);
        curvatureChange += std::fabs(curvature_[w] - fanIntegralCurvature(w, fan_.data(), n));
      }
    }
  };
  ring(c.remove);
  ring(c.keep);
  {
    const size_t n = gatherFan(c.keep, &c, removedFaces, removedCount);
    curvatureChange += std::fabs(curvature_[c.remove] + curvature_[c.keep] - fanIntegralCurvature(c.keep, fan_.data(), n));
  }
  return kTangentScale * options_.tangentWeight * tangent + curvatureScale_ * curvatureChange;
}

// The best placement for collapsing edge (a, b) under the boundary / seam rules, with its cost.
Collapse Simplifier::evaluate(uint32_t a, uint32_t b) {
  Collapse result;
  const int fa = featureCount_[a], fb = featureCount_[b];
  Quadric q = quadrics_[a];
  q += quadrics_[b];
  const Vec3d pa = positions_[a], pb = positions_[b];
  result.featureCollapse = fa != 0 || fb != 0;
  if (fa == 0 && fb == 0) {
    // Free: the optimum if A is invertible and the point stays near the edge, else the best of
    // the endpoints and the midpoint.
    Vec3d best;
    const Vec3d mid = lerp(pa, pb, 0.5);
    if (!q.optimum(best) || length(best - mid) > length(pb - pa)) {
      const double ca = q.evaluate(pa), cb = q.evaluate(pb), cm = q.evaluate(mid);
      best = ca <= cb && ca <= cm ? pa : (cb <= cm ? pb : mid);
    }
    result.remove = a, result.keep = b, result.position = best;
    const Vec3d e = pb - pa;
    const double ee = dot(e, e);
    result.t = ee > 0 ? std::clamp(dot(best - pa, e) / ee, 0.0, 1.0) : 0.5;
    result.atKeep = best.x == pb.x && best.y == pb.y && best.z == pb.z;
  } else if (fa == 0 || fb == 0) {
    // One endpoint on a boundary / seam: the other one moves onto it.
    result.keep = fa ? a : b;
    result.remove = fa ? b : a;
    result.position = positions_[result.keep];
    result.atKeep = true;
  } else {
    // Both on features: only along a feature edge, and only a vertex inside a feature curve
    // (exactly two feature edges) may move; corners and junctions stay.
    if (!isFeatureEdge(a, b)) return result;
    const bool aMoves = fa == 2, bMoves = fb == 2;
    if (!aMoves && !bMoves) return result;
    const double costAtB = aMoves ? q.evaluate(pb) : std::numeric_limits<double>::infinity();
    const double costAtA = bMoves ? q.evaluate(pa) : std::numeric_limits<double>::infinity();
    result.keep = costAtB <= costAtA ? b : a;
    result.remove = costAtB <= costAtA ? a : b;
    result.position = positions_[result.keep];
    result.atKeep = true;
  }
  result.legal = true;
  result.cost = q.evaluate(result.position);
  if (ddem_) {
    uint32_t removed[3];
    const size_t n = std::min<size_t>(edgeFaces(result.remove, result.keep, removed), 3);
    result.cost += ddemTerms(result, removed, n);
  }
  if (result.cost < kCostNoise * diagonal_ * diagonal_) result.cost = 0.0;
  return result;
}

bool Simplifier::legal(const Collapse& c, SimplifyStats& stats) {
  const uint32_t r = c.remove, k = c.keep;
  uint32_t shared[3];
  const size_t sharedCount = edgeFaces(r, k, shared);
  if (sharedCount < 1 || sharedCount > 2) return ++stats.refusedTopology, false;
  // Link condition: the common neighbours are exactly the opposite vertices of the edge's faces.
  uint32_t opposite[2] = {kNone, kNone};
  for (size_t i = 0; i < sharedCount; ++i) {
    for (uint32_t w : tris_[shared[i]]) {
      if (w != r && w != k) opposite[i] = w;
    }
  }
  if (sharedCount == 2 && opposite[0] == opposite[1]) return ++stats.refusedTopology, false;
  const uint32_t s1 = ++stampCounter_;
  for (uint32_t f : vertexFaces_[r]) {
    for (uint32_t w : tris_[f]) stamp_[w] = s1;
  }
  const uint32_t s2 = ++stampCounter_;
  size_t common = 0;
  for (uint32_t f : vertexFaces_[k]) {
    for (uint32_t w : tris_[f]) {
      if (w == r || w == k || stamp_[w] != s1) continue;
      stamp_[w] = s2;
      ++common;
    }
  }
  if (common != sharedCount) return ++stats.refusedTopology, false;
  // A tetrahedron (or a lone triangle / pair) would collapse to nothing or to a doubled face.
  if (sharedCount == 2 && vertexFaces_[r].size() == 3 && vertexFaces_[k].size() == 3) return ++stats.refusedTopology, false;
  if (vertexFaces_[r].size() + vertexFaces_[k].size() <= 2 * sharedCount) return ++stats.refusedTopology, false;
  // Per-corner UVs: every surviving corner of `remove` must map to a UV of `keep` on its side.
  if (!cornerUvs_.empty() && c.atKeep) {
    for (uint32_t f : vertexFaces_[r]) {
      if (f == shared[0] || (sharedCount == 2 && f == shared[1])) continue;
      const uint32_t uvR = cornerUvs_[cornerOf(f, r)];
      bool found = false;
      for (size_t i = 0; i < sharedCount; ++i) found |= cornerUvs_[cornerOf(shared[i], r)] == uvR;
      if (!found) return ++stats.refusedTopology, false;
    }
    if (sharedCount == 2 && cornerUvs_[cornerOf(shared[0], r)] == cornerUvs_[cornerOf(shared[1], r)] &&
        cornerUvs_[cornerOf(shared[0], k)] != cornerUvs_[cornerOf(shared[1], k)]) {
      return ++stats.refusedTopology, false;
    }
  }
  // Geometry: no flipped normals, no new needles.
  auto checkFaces = [&](uint32_t v) -> int {
    for (uint32_t f : vertexFaces_[v]) {
      const auto& t = tris_[f];
      if (t[0] == (v == r ? k : r) || t[1] == (v == r ? k : r) || t[2] == (v == r ? k : r)) continue;
      Vec3d p[3], q[3];
      for (int j = 0; j < 3; ++j) {
        p[j] = positions_[t[j]];
        q[j] = t[j] == v ? c.position : p[j];
      }
      const Vec3d nOld = cross(p[1] - p[0], p[2] - p[0]), nNew = cross(q[1] - q[0], q[2] - q[0]);
      const double lo = length(nOld), ln = length(nNew);
      if (!(ln > 0) || (lo > 0 && dot(nOld, nNew) < kMinNormalDot * lo * ln)) return 1;
      const double qualityNew = triangleQuality(q[0], q[1], q[2]);
      if (qualityNew < options_.minTriangleQuality && qualityNew < triangleQuality(p[0], p[1], p[2])) return 2;
    }
    return 0;
  };
  int problem = checkFaces(r);
  if (!problem && !c.atKeep) problem = checkFaces(k);
  if (problem == 1) return ++stats.refusedFlip, false;
  if (problem == 2) return ++stats.refusedQuality, false;
  return true;
}

void Simplifier::apply(const Collapse& c) {
  const uint32_t r = c.remove, k = c.keep;
  uint32_t shared[3];
  const size_t sharedCount = std::min<size_t>(edgeFaces(r, k, shared), 2);
  // UV mapping remove → keep per side, and the single UVs of free vertices.
  uint32_t uvFrom[2] = {kNone, kNone}, uvTo[2] = {kNone, kNone};
  if (!cornerUvs_.empty()) {
    for (size_t i = 0; i < sharedCount; ++i) {
      uvFrom[i] = cornerUvs_[cornerOf(shared[i], r)];
      uvTo[i] = cornerUvs_[cornerOf(shared[i], k)];
    }
  }
  for (size_t i = 0; i < sharedCount; ++i) {
    const uint32_t f = shared[i];
    faceRemoved_[f] = true;
    --faceCount_;
    for (uint32_t w : tris_[f]) {
      auto& list = vertexFaces_[w];
      auto it = std::find(list.begin(), list.end(), f);
      if (it != list.end()) *it = list.back(), list.pop_back();
    }
  }
  for (uint32_t f : vertexFaces_[r]) {
    const uint32_t corner = cornerOf(f, r);
    tris_[f][corner - 3 * f] = k;
    if (!cornerUvs_.empty() && c.atKeep) {
      for (size_t i = 0; i < sharedCount; ++i) {
        if (cornerUvs_[corner] == uvFrom[i]) {
          cornerUvs_[corner] = uvTo[i];
          break;
        }
      }
    }
    vertexFaces_[k].push_back(f);
  }
  vertexFaces_[r].clear();
  vertexFaces_[r].shrink_to_fit();
  vertexAlive_[r] = false;
  positions_[k] = c.position;
  quadrics_[k] += quadrics_[r];
  const float t = float(c.t);
  if (!vertexNormals_.empty()) vertexNormals_[k] = vertexNormals_[r] * (1.0f - t) + vertexNormals_[k] * t;
  if (!vertexUvs_.empty()) {
    const Vec2f a = vertexUvs_[r], b = vertexUvs_[k];
    vertexUvs_[k] = {a.x * (1.0f - t) + b.x * t, a.y * (1.0f - t) + b.y * t};
  }
  if (!cornerUvs_.empty() && !c.atKeep && uvFrom[0] != kNone) {
    // Both endpoints free of seams: one UV each, interpolated into a new value.
    const Vec2f a = uvValues_[uvFrom[0]], b = uvValues_[uvTo[0]];
    const uint32_t index = uint32_t(uvValues_.size());
    uvValues_.push_back({a.x * (1.0f - t) + b.x * t, a.y * (1.0f - t) + b.y * t});
    for (uint32_t f : vertexFaces_[k]) cornerUvs_[cornerOf(f, k)] = index;
  }
  ++versions_[k];
  ++collapses_;

  // Refresh the cached per-vertex state of the new vertex and its ring.
  const uint32_t s = ++stampCounter_;
  stamp_[k] = s;
  std::vector<uint32_t>& ring = ringScratch_;
  ring.clear();
  ring.push_back(k);
  for (uint32_t f : vertexFaces_[k]) {
    for (uint32_t w : tris_[f]) {
      if (stamp_[w] != s) stamp_[w] = s, ring.push_back(w);
    }
  }
  // When neither endpoint touched a feature edge, the fans of remove and keep were each one
  // material with one UV per vertex, and the link condition keeps every edge manifold, so no
  // feature count in the ring can change: the recount (quadratic in valence) is only needed
  // around boundaries and seams.
  const bool nearFeature = c.featureCollapse;
  for (uint32_t w : ring) {
    if (nearFeature) featureCount_[w] = uint8_t(std::min(countFeatureEdges(w), 255));
    if (curvatureOn_) {
      const size_t n = gatherFan(w, nullptr, nullptr, 0);
      curvature_[w] = fanIntegralCurvature(w, fan_.data(), n);
    }
  }
  for (size_t i = 1; i < ring.size(); ++i) {
    const Collapse e = evaluate(k, ring[i]);
    if (e.legal) {
      heap_.push_back({e.cost, k, ring[i], versions_[k], versions_[ring[i]]});
      std::push_heap(heap_.begin(), heap_.end());
    }
  }
}

void Simplifier::compactHeap() {
  auto stale = [&](const HeapEntry& e) { return !current(e); };
  heap_.erase(std::remove_if(heap_.begin(), heap_.end(), stale), heap_.end());
  std::make_heap(heap_.begin(), heap_.end());
  compactAt_ = heap_.size() + heap_.size() / 16 + 1024;
}

void Simplifier::fillHeap() {
  heap_.clear();
  for (uint32_t f = 0; f < tris_.size(); ++f) {
    if (faceRemoved_[f]) continue;
    for (int j = 0; j < 3; ++j) {
      const uint32_t a = tris_[f][j], b = tris_[f][(j + 1) % 3];
      if (a > b) {
        // Pushed from the twin face unless this is a boundary edge.
        bool twin = false;
        for (uint32_t g : vertexFaces_[a]) {
          const auto& t = tris_[g];
          for (int i = 0; i < 3; ++i) twin |= t[i] == b && t[(i + 1) % 3] == a;
        }
        if (twin) continue;
      }
      const Collapse e = evaluate(a, b);
      if (e.legal) heap_.push_back({e.cost, a, b, versions_[a], versions_[b]});
    }
  }
  std::make_heap(heap_.begin(), heap_.end());
  compactAt_ = heap_.size() + heap_.size() / 16 + 1024;
}

PolygonMesh Simplifier::run(SimplifyStats& stats) {
  size_t target = 0;
  double maxError = std::numeric_limits<double>::infinity();
  if (options_.targetFaces > 0) target = options_.targetFaces;
  if (!std::isnan(options_.ratio)) target = size_t(std::llround(options_.ratio * double(facesIn_)));
  if (!std::isnan(options_.maxError)) maxError = options_.maxError;

  stats.facesIn = facesIn_;
  size_t collapsesAtFill = 0;
  bool first = true;
  while (faceCount_ > target) {
    if (heap_.empty()) {
      if (!first && collapses_ == collapsesAtFill) break;
      first = false;
      collapsesAtFill = collapses_;
      fillHeap();
      if (heap_.empty()) break;
    }
    // Every collapse leaves the entries of its endpoints stale; sifting past them dominated the
    // run time, so once the heap exceeds 2 entries per face (a closed mesh has 1.5 edges per
    // face) they go in one linear pass instead of being popped one by one. compactAt_ (the last
    // compacted size + 1/16) keeps that amortised O(1) per push where most entries are live,
    // e.g. on meshes with many boundary edges.
    if (heap_.size() > std::max(2 * faceCount_, compactAt_)) compactHeap();
    std::pop_heap(heap_.begin(), heap_.end());
    const HeapEntry entry = heap_.back();
    heap_.pop_back();
    if (!current(entry)) continue;
    const Collapse c = evaluate(entry.a, entry.b);
    if (!c.legal) continue;
    if (c.cost > entry.cost * (1.0 + 1e-9) + kCostNoise * diagonal_ * diagonal_) {
      // DDEM: the edge's cell (its T and C) changed since the entry was pushed.
      heap_.push_back({c.cost, entry.a, entry.b, entry.versionA, entry.versionB});
      std::push_heap(heap_.begin(), heap_.end());
      continue;
    }
    const double error = relativeError(c);
    if (error > maxError) break;
    uint32_t shared[3];
    if (faceCount_ < target + std::min<size_t>(edgeFaces(c.remove, c.keep, shared), 2)) continue;  // would overshoot
    if (!legal(c, stats)) continue;
    apply(c);
    stats.maxCost = std::max(stats.maxCost, error);
  }
  stats.collapses = collapses_;
  stats.facesOut = faceCount_;
  return output();
}

PolygonMesh Simplifier::output() const {
  PolygonMesh out;
  std::vector<uint32_t> remap(positions_.size(), kNone);
  std::vector<uint32_t> uvRemap(uvValues_.size(), kNone);
  for (uint32_t f = 0; f < tris_.size(); ++f) {
    if (faceRemoved_[f]) continue;
    for (int j = 0; j < 3; ++j) {
      const uint32_t v = tris_[f][j];
      if (remap[v] == kNone) {
        remap[v] = uint32_t(out.positions.size());
        const Vec3d& p = positions_[v];
        out.positions.push_back(Vec3f(float(p.x), float(p.y), float(p.z)));
        if (!vertexNormals_.empty()) {
          const Vec3f n = vertexNormals_[v];
          const float l = length(n);
          out.normals.values.push_back(l > 0 ? n / l : n);
        }
        if (!vertexUvs_.empty()) out.uvs.values.push_back(vertexUvs_[v]);
      }
      out.faceIndices.push_back(remap[v]);
      if (!cornerUvs_.empty()) {
        const uint32_t uv = cornerUvs_[3 * f + j];
        if (uvRemap[uv] == kNone) uvRemap[uv] = uint32_t(out.uvs.values.size()), out.uvs.values.push_back(uvValues_[uv]);
        out.uvs.indices.push_back(uvRemap[uv]);
      }
    }
    out.faceSizes.push_back(3);
    if (!faceMaterials_.empty()) out.faceMaterials.push_back(faceMaterials_[f]);
  }
  out.materials = materials_;
  return out;
}

}  // namespace

double discreteCurvature(const PolygonMesh& triangles, uint32_t vertex) {
  std::vector<FanTriangle> fan;
  for (size_t f = 0; f < triangles.faceCount(); ++f) {
    const uint32_t* idx = &triangles.faceIndices[3 * f];
    if (idx[0] != vertex && idx[1] != vertex && idx[2] != vertex) continue;
    FanTriangle t;
    for (int k = 0; k < 3; ++k) t.id[k] = idx[k], t.p[k] = toDouble(triangles.positions[idx[k]]);
    fan.push_back(t);
  }
  return fanCurvature(vertex, fan.data(), fan.size());
}

PolygonMesh simplify(const PolygonMesh& mesh, const SimplifyOptions& options, const std::string& source,
                     SimplifyStats* stats) {
  const int targets = (options.targetFaces > 0) + !std::isnan(options.ratio) + !std::isnan(options.maxError);
  if (targets != 1) {
    throw InputError({source, 0, 0, "target_faces"},
                     "simplify needs exactly one of target_faces, ratio and max_error (" + std::to_string(targets) +
                         " given)");
  }
  if (!std::isnan(options.ratio) && !(options.ratio > 0 && options.ratio < 1)) {
    throw InputError({source, 0, 0, "ratio"}, "ratio must lie in (0, 1), got " + std::to_string(options.ratio));
  }
  if (!std::isnan(options.maxError) && !(options.maxError >= 0 && std::isfinite(options.maxError))) {
    throw InputError({source, 0, 0, "max_error"}, "max_error must be a finite number ≥ 0");
  }
  if (!(options.tangentWeight >= 0) || !(options.curvatureWeight >= 0)) {
    throw InputError({source, 0, 0, "tangent_weight"}, "DDEM weights must be ≥ 0");
  }
  if (!(options.minTriangleQuality >= 0 && options.minTriangleQuality < 1)) {
    throw InputError({source, 0, 0, "min_triangle_quality"}, "min_triangle_quality must lie in [0, 1)");
  }
  SimplifyStats local;
  if (stats) *stats = SimplifyStats{};
  Simplifier simplifier(mesh, options, source);
  PolygonMesh out = simplifier.run(stats ? *stats : local);
  return out;
}

}  // namespace geri
