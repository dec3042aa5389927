// Edge-collapse simplification of triangle meshes.
//   QEM:  Garland & Heckbert 1997, "Surface Simplification Using Quadric Error Metrics".
//   DDEM: Kim, Kim & Lee 2002, "Discrete Differential Error Metric for Surface Simplification".
//
// Design: an indexed triangle array whose corners are threaded into one singly linked list per
// vertex (its incident faces; no per-vertex allocations, and a face's links share its cache
// lines), vertices renumbered along a Morton curve for locality, per-vertex version counters
// that make collapse candidates stale lazily, and per-vertex feature-edge counts recomputed
// only around collapses touching a feature. Two schedules (see runPasses and runGreedy): QEM
// in sorted passes over all edges, parallel in costing and sorting; DDEM, whose costs depend on
// the neighbourhood, strictly cheapest first from a heap. The legality checks (link condition,
// normal flips, triangle quality, boundary/seam rules) run when a collapse is about to be taken.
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
//   * DDEM orders collapses by cost / √w, w the quadric weight of the two endpoints (the input
//     area they stand for, in mean face areas): see kPriorityWeightPower.
//   * Reported errors (SimplifyStats::maxCost, SimplifyOptions::maxError) are √cost / d.
#include "geri/geometry/simplify.h"

#include "geri/geometry/curvature.h"
#include "geri/geometry/mesh_ops.h"

#include "common/huge_page_allocator.h"
#include "common/vec3d.h"
#include "simplification/simplify_internal.h"

#include "geri/core/error.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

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
// The optimal placement is taken up to this many edge lengths from the edge's midpoint.
constexpr double kMaxOptimumDistance = 4.0;
// DDEM calibration. T (Σ area′·‖n − n′‖², length²) is on Q's scale by construction; 2 was the
// best of 0.1…10 on fandisk (Hausdorff at 700 / 325 faces 0.0013 / 0.0026, QEM 0.0017 / 0.0028–
// 0.0032 depending on tie order). C: the paper's area-normalised curvature grows like 1/edge
// length near a crease, and at the former default (1e-4·d³) it tripled fandisk's Hausdorff
// distance (0.0097 vs 0.0017); integrated over the vertex area (the form used now, scaled by d),
// every weight from 1 down to 1e-6 still made it worse at 325 faces than T alone (0.0033–0.0068),
// so its weight defaults to 0 (simplify.h) and it is not computed until asked for.
constexpr double kTangentScale = 2.0;
constexpr double kCurvatureScale = 1.0;
// DDEM heap order: cost / w^kPriorityWeightPower. The area-weighted cost is an integral over the
// input area a vertex stands for, so a small detailed part (a claw, a thin ridge, made of small
// triangles) is cheap to destroy however far it moves, and the Hausdorff distance, a maximum,
// is decided there. Dividing by w (power 1, the mean squared distance) trades that for RMS
// distance; √w kept both: big mesh at 10 % Hausdorff 1.22e-4 (1.63e-4 with power 0, 1.23e-4
// with 1; RMS 2.13e-5 against 2.10e-5 and 2.35e-5), and no peer ahead on any of the 8 benchmark
// cases. On the chamfered box of the tests, below its exact 60 faces, no power tried (0, ½, 1)
// brought DDEM's mean normal deviation down to QEM's: that gap is the greedy schedule's (see
// the test).
constexpr double kPriorityWeightPower = 0.5;
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

using detail::Vec3d;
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
  // v = −A⁻¹b when A is invertible in practice: det(A) against (trace/3)³, i.e. the product of
  // the eigenvalues against that of their mean (scale-free; 1e-6 ≈ smallest/largest eigenvalue
  // 3e-7). A stricter bound (1e-4, as this was) sends the gently curved parts of dense smooth
  // meshes, whose quadrics are nearly flat, to the endpoint fallback: on the 1.4M-face test mesh
  // at 10 % that cost 10 % in Hausdorff distance, and 20 % on the armadillo at 1 %.
  bool optimum(Vec3d& v) const {
    const double scale = (a00 + a11 + a22) / 3.0;
    if (!(scale > 0)) return false;
    const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
    const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
    const double det = a00 * c00 + a01 * c01 + a02 * c02;
    if (!(std::fabs(det) > 1e-6 * scale * scale * scale)) return false;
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

// A triangle of a vertex's fan (ids after any virtual collapse, and positions), as the
// curvature module takes it.
using FanTriangle = CurvatureFanTriangle;

// (|κ1| + |κ2|) · vertex area: the curvature integrated over the vertex's share of its fan.
double fanIntegralCurvature(uint32_t center, const FanTriangle* fan, size_t count) {
  double area = 0;
  const double curvature = fanAbsolutePrincipalCurvatureSum(center, fan, count, &area);
  return curvature * area;
}

// 16 bytes, so that sifting through a heap of millions touches half the cache lines: the
// collapse's priority (Collapse::priority; the cost itself for QEM) in single precision (it only
// orders the collapses; each is re-evaluated in double when popped) and the low 16 bits of the endpoints' versions (a vertex moved 65,536 times between
// push and pop would pass for current; its collapse is still re-evaluated and re-checked).
struct HeapEntry {
  float cost;
  uint32_t a, b;
  uint16_t versionA, versionB;
};
static_assert(sizeof(HeapEntry) == 16);
// Ties in cost go by vertex ids, so the order (and the result) is the same for any thread count.
// (Function objects rather than functions, so that the sorts inline the comparison.)
struct CheaperCandidate {
  bool operator()(const HeapEntry& x, const HeapEntry& y) const {
    return x.cost < y.cost || (x.cost == y.cost && (x.a < y.a || (x.a == y.a && x.b < y.b)));
  }
};
// Sorts by cost, stably (ties keep their order, which is the same for any thread count): a
// least-significant-digit radix sort on the cost's bits, which order like the values since costs
// are never negative; three passes of 11 bits, far cheaper than comparison sorting millions.
void sortByCost(detail::LargeVector<HeapEntry>& entries, detail::LargeVector<HeapEntry>& scratch) {
  constexpr int kBits = 11, kBuckets = 1 << kBits;
  scratch.resize(entries.size());
  auto key = [](const HeapEntry& e) {
    uint32_t bits;
    std::memcpy(&bits, &e.cost, 4);
    return bits;
  };
  for (int shift = 0; shift < 32; shift += kBits) {
    std::vector<size_t> start(kBuckets + 1, 0);
    for (const HeapEntry& e : entries) ++start[((key(e) >> shift) & (kBuckets - 1)) + 1];
    if (start[1 + ((key(entries.front()) >> shift) & (kBuckets - 1))] == entries.size()) continue;  // one bucket
    for (int i = 0; i < kBuckets; ++i) start[i + 1] += start[i];
    for (const HeapEntry& e : entries) scratch[start[(key(e) >> shift) & (kBuckets - 1)]++] = e;
    entries.swap(scratch);
  }
}

// The heap order of std::push_heap / pop_heap for a min-heap.
struct LaterCandidate {
  bool operator()(const HeapEntry& x, const HeapEntry& y) const { return CheaperCandidate()(y, x); }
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
  double priority = 0.0;  // the heap order: cost (QEM) or cost / √w (DDEM)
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
  void reorderForLocality(const Vec3d& lo, const Vec3d& hi);
  size_t edgeFaces(uint32_t a, uint32_t b, uint32_t* out) const;
  bool isFeatureEdge(uint32_t a, uint32_t b) const;
  static constexpr size_t kMaxSpokes = 128;
  struct Spoke {
    uint32_t other, face;
    bool feature;
  };
  // The spokes of x (up to kMaxSpokes: valence ≤ 64), each marked whether its edge is a feature.
  size_t featureSpokes(uint32_t x, Spoke* spokes) const;
  int countFeatureEdges(uint32_t x) const;
  // The number of distinct neighbours whose spoke is a feature.
  static int featureEdgeCount(const Spoke* spokes, size_t n);
  uint32_t cornerOf(uint32_t face, uint32_t vertex) const {
    const auto& t = tris_[face];
    return 3 * face + (t[0] == vertex ? 0 : (t[1] == vertex ? 1 : 2));
  }
  Collapse evaluate(uint32_t a, uint32_t b);
  double ddemTerms(const Collapse& c, const uint32_t* removedFaces, size_t removedCount);
  size_t gatherFan(uint32_t x, const Collapse* virt, const uint32_t* removedFaces, size_t removedCount);
  // Whether collapse c keeps the mesh manifold, unflipped and free of new needles; *removedFaces
  // receives how many faces it would remove.
  bool legal(const Collapse& c, SimplifyStats& stats, size_t* removedFaces);
  void apply(const Collapse& c);
  void pushEdgesAround(uint32_t v);
  void collectCandidates(bool sorted);
  void runPasses(size_t target, double maxError, SimplifyStats& stats);
  void runGreedy(size_t target, double maxError, SimplifyStats& stats);
  bool take(const Collapse& c, size_t target, SimplifyStats& stats);
  void pushCandidate(const Collapse& c, uint32_t a, uint32_t b);
  // Neither endpoint moved or vanished since the entry was pushed.
  // (A removed vertex's version is kDead, which no entry carries.)
  bool current(const HeapEntry& e) const {
    const uint32_t va = versions_[e.a], vb = versions_[e.b];
    return va != kNone && vb != kNone && uint16_t(va) == e.versionA && uint16_t(vb) == e.versionB;
  }
  HeapEntry entryFor(const Collapse& c, uint32_t a, uint32_t b) const {
    return {float(c.priority), a, b, uint16_t(versions_[a]), uint16_t(versions_[b])};
  }
  bool alive(uint32_t v) const { return versions_[v] != kNone; }
  // The faces around v, as a range over its corner list.
  struct FaceRange {
    const uint32_t* next;
    uint32_t first;
    struct Iterator {
      const uint32_t* next;
      uint32_t corner;
      uint32_t operator*() const { return corner / 3; }
      Iterator& operator++() { corner = next[corner]; return *this; }
      bool operator!=(const Iterator& o) const { return corner != o.corner; }
    };
    Iterator begin() const { return {next, first}; }
    Iterator end() const { return {next, kNone}; }
  };
  FaceRange facesOf(uint32_t v) const { return {nextCorner_.data(), firstCorner_[v]}; }
  void unlinkCorner(uint32_t v, uint32_t corner);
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
  detail::LargeVector<Vec3d> positions_;
  detail::LargeVector<std::array<uint32_t, 3>> tris_;
  std::vector<bool> faceRemoved_;
  detail::LargeVector<int32_t> faceMaterials_;
  // Not the shared mesh/vertex_adjacency.h: its compressed rows are built once for a fixed face
  // list, while a collapse moves the removed vertex's corners to the kept one; these lists take
  // that as one O(1) splice.
  detail::LargeVector<uint32_t> firstCorner_;  // per vertex: its first corner (3·face + k), or kNone
  detail::LargeVector<uint32_t> nextCorner_;   // per corner: the next corner of the same vertex, or kNone
  detail::LargeVector<uint32_t> valence_;      // per vertex: the number of faces in its list
  detail::LargeVector<Quadric> quadrics_;
  detail::LargeVector<uint32_t> versions_;     // per vertex: bumped when it moves; kNone once removed
  detail::LargeVector<uint8_t> featureCount_;
  // Greedy: a collapse at this vertex was refused (topology, flip, needle) since its fan last
  // changed; a collapse nearby may make it legal, so its edges are costed again then.
  std::vector<bool> refused_;
  std::vector<double> curvature_;  // DDEM: cached integral (|κ1|+|κ2|)·area per vertex
  detail::LargeVector<uint32_t> stamp_;
  uint32_t stampCounter_ = 0;
  detail::LargeVector<HeapEntry> candidates_;  // this pass's collapses, cheapest first; or the greedy heap
  size_t compactAt_ = 0;               // greedy: the heap size that triggers a compaction
  bool greedy_ = false;
  std::vector<detail::LargeVector<HeapEntry>> candidateBlocks_;
  detail::LargeVector<HeapEntry> sortScratch_;
  std::vector<FanTriangle> fan_;
  std::vector<uint32_t> ringScratch_;

  // Attributes.
  std::vector<Vec3f> vertexNormals_;   // per-vertex input normals, else empty
  std::vector<Vec3f> vertexColors_;    // per-vertex colours (per-corner ones: a vertex's first corner's), else empty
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
  if (!mesh.colors.perCorner()) {
    vertexColors_ = mesh.colors.values;
  } else {
    // Colour seams are not kept: each vertex takes the colour of the first corner that uses it.
    vertexColors_.assign(vertexCount, Vec3f(1.0f));
    std::vector<char> seen(vertexCount, 0);
    for (size_t c = 0; c < mesh.faceIndices.size(); ++c)
      if (!seen[mesh.faceIndices[c]]) {
        seen[mesh.faceIndices[c]] = 1;
        vertexColors_[mesh.faceIndices[c]] = mesh.colors.values[mesh.colors.indices[c]];
      }
  }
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
  reorderForLocality(lo, hi);
  faceRemoved_.assign(tris_.size(), false);

  firstCorner_.assign(vertexCount, kNone);
  nextCorner_.assign(3 * tris_.size(), kNone);
  valence_.assign(vertexCount, 0);
  double totalArea = 0;
  for (uint32_t f = uint32_t(tris_.size()); f-- > 0;) {  // backwards, so each list runs in face order
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t v = tris_[f][k];
      nextCorner_[3 * f + k] = firstCorner_[v];
      firstCorner_[v] = 3 * f + k;
      ++valence_[v];
    }
  }
  for (uint32_t f = 0; f < tris_.size(); ++f) {
    const auto& t = tris_[f];
    totalArea += 0.5 * length(cross(positions_[t[1]] - positions_[t[0]], positions_[t[2]] - positions_[t[0]]));
  }
  const double meanArea = tris_.empty() ? 1.0 : totalArea / double(tris_.size());
  faceWeight_ = meanArea > 0 ? 1.0 / meanArea : 1.0;

  versions_.assign(vertexCount, 0);
  for (size_t v = 0; v < vertexCount; ++v) {
    if (valence_[v] == 0) versions_[v] = kNone;
  }
  stamp_.assign(vertexCount, 0);

  // Quadrics: area-weighted face planes, plus constraint planes along feature edges, gathered
  // per vertex (in parallel, and in the same order whatever the thread count). A feature edge
  // a → b of face f adds the plane through it perpendicular to f to both a and b.
  quadrics_.assign(vertexCount, Quadric{});
  featureCount_.assign(vertexCount, 0);
  auto featurePlane = [&](uint32_t a, uint32_t b, const Vec3d& n) {
    const Vec3d e = positions_[b] - positions_[a];
    Vec3d m = cross(e, n);
    const double ml = length(m);
    if (!(ml > 0)) return Quadric{};
    m = m * (1.0 / ml);
    return Quadric::plane(m, -dot(m, positions_[a]), kFeatureWeight * dot(e, e) * faceWeight_);
  };
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(vertexCount), 4096), [&](const tbb::blocked_range<uint32_t>& range) {
    for (uint32_t v = range.begin(); v < range.end(); ++v) {
      if (!alive(v)) continue;
      Quadric q;
      auto facePlane = [&](uint32_t f, Vec3d& n) {
        const auto& t = tris_[f];
        const Vec3d p0 = positions_[t[0]], p1 = positions_[t[1]], p2 = positions_[t[2]];
        n = cross(p1 - p0, p2 - p0);
        const double len = length(n);
        if (!(len > 0)) return false;
        n = n * (1.0 / len);
        q += Quadric::plane(n, -dot(n, p0), 0.5 * len * faceWeight_);
        return true;
      };
      int features = 3;  // (countFeatureEdges' figure for a hub)
      if (2 * valence_[v] <= kMaxSpokes) {
        Spoke spokes[kMaxSpokes];
        const size_t n = featureSpokes(v, spokes);
        features = featureEdgeCount(spokes, n);
        for (size_t i = 0; i < n; i += 2) {  // two spokes per face
          Vec3d normal;
          if (!facePlane(spokes[i].face, normal)) continue;
          for (size_t j = i; j < i + 2; ++j) {
            if (spokes[j].feature) q += featurePlane(v, spokes[j].other, normal);
          }
        }
      } else {
        for (uint32_t f : facesOf(v)) {
          Vec3d normal;
          if (!facePlane(f, normal)) continue;
          const auto& t = tris_[f];
          const int k = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
          const uint32_t next = t[(k + 1) % 3], prev = t[(k + 2) % 3];
          if (isFeatureEdge(v, next)) q += featurePlane(v, next, normal);
          if (isFeatureEdge(prev, v)) q += featurePlane(prev, v, normal);
        }
      }
      quadrics_[v] = q;
      featureCount_[v] = uint8_t(std::min(features, 255));
    }
  });

  ddem_ = options_.method == SimplifyMethod::Ddem;
  curvatureScale_ = kCurvatureScale * options_.curvatureWeight * diagonal_;
  curvatureOn_ = ddem_ && curvatureScale_ > 0;
  if (curvatureOn_) {
    curvature_.assign(vertexCount, 0.0);
    for (uint32_t v = 0; v < vertexCount; ++v) {
      if (!alive(v)) continue;
      const size_t n = gatherFan(v, nullptr, nullptr, 0);
      curvature_[v] = fanIntegralCurvature(v, fan_.data(), n);
    }
  }
}

// Renumbers vertices along a Morton curve and sorts the faces by their first vertex, so that
// neighbours share cache lines: every collapse touches a few dozen scattered vertex records,
// and in file order (e.g. after subdivision) those are mostly cache misses.
void Simplifier::reorderForLocality(const Vec3d& lo, const Vec3d& hi) {
  const size_t vertexCount = positions_.size();
  if (vertexCount < 4096) return;
  auto spread = [](uint64_t x) {  // 21 bits to every third of 63
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffull;
    x = (x | x << 16) & 0x1f0000ff0000ffull;
    x = (x | x << 8) & 0x100f00f00f00f00full;
    x = (x | x << 4) & 0x10c30c30c30c30c3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
  };
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const double scale = extent > 0 ? double(0x1fffff) / extent : 0.0;
  detail::LargeVector<std::pair<uint64_t, uint32_t>> keyed(vertexCount);
  tbb::parallel_for(size_t(0), vertexCount, [&](size_t v) {
    const Vec3d& p = positions_[v];
    const uint64_t x = uint64_t((p.x - lo.x) * scale), y = uint64_t((p.y - lo.y) * scale), z = uint64_t((p.z - lo.z) * scale);
    keyed[v] = {spread(x) | spread(y) << 1 | spread(z) << 2, uint32_t(v)};
  });
  tbb::parallel_sort(keyed.begin(), keyed.end());
  detail::LargeVector<uint32_t> newIndex(vertexCount);
  for (uint32_t i = 0; i < vertexCount; ++i) newIndex[keyed[i].second] = i;
  auto permute = [&](auto& values) {
    if (values.empty()) return;
    std::remove_reference_t<decltype(values)> sorted(values.size());
    for (uint32_t i = 0; i < vertexCount; ++i) sorted[i] = values[keyed[i].second];
    values.swap(sorted);
  };
  permute(positions_);
  permute(vertexNormals_);
  permute(vertexColors_);
  permute(vertexUvs_);
  for (auto& t : tris_) t = {newIndex[t[0]], newIndex[t[1]], newIndex[t[2]]};

  detail::LargeVector<std::pair<uint32_t, uint32_t>> faceKey(tris_.size());
  for (uint32_t f = 0; f < tris_.size(); ++f) faceKey[f] = {std::min({tris_[f][0], tris_[f][1], tris_[f][2]}), f};
  tbb::parallel_sort(faceKey.begin(), faceKey.end());
  detail::LargeVector<std::array<uint32_t, 3>> sortedTris(tris_.size());
  for (size_t i = 0; i < faceKey.size(); ++i) sortedTris[i] = tris_[faceKey[i].second];
  tris_.swap(sortedTris);
  if (!faceMaterials_.empty()) {
    detail::LargeVector<int32_t> sorted(faceMaterials_.size());
    for (size_t i = 0; i < faceKey.size(); ++i) sorted[i] = faceMaterials_[faceKey[i].second];
    faceMaterials_.swap(sorted);
  }
  if (!cornerUvs_.empty()) {
    std::vector<uint32_t> sorted(cornerUvs_.size());
    for (size_t i = 0; i < faceKey.size(); ++i) {
      for (int k = 0; k < 3; ++k) sorted[3 * i + k] = cornerUvs_[3 * faceKey[i].second + k];
    }
    cornerUvs_.swap(sorted);
  }
}

// The faces containing both a and b (up to 3 stored; the count is exact).
size_t Simplifier::edgeFaces(uint32_t a, uint32_t b, uint32_t* out) const {
  size_t n = 0;
  for (uint32_t f : facesOf(a)) {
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

size_t Simplifier::featureSpokes(uint32_t x, Spoke* spokes) const {
  // Spokes (neighbour, face), two per face; an edge is a feature unless its neighbour appears in
  // exactly two faces that agree on material and UVs. Neighbours are matched through the spokes
  // sorted by neighbour (keys neighbour·2³² + spoke), linear after the sort where comparing every
  // pair of spokes was quadratic in the valence (a fifth of the whole QEM run on a closed mesh).
  size_t n = 0;
  for (uint32_t f : facesOf(x)) {
    const auto& t = tris_[f];
    const int k = t[0] == x ? 0 : (t[1] == x ? 1 : 2);
    spokes[n++] = {t[(k + 1) % 3], f, false};
    spokes[n++] = {t[(k + 2) % 3], f, false};
  }
  uint64_t order[kMaxSpokes];
  for (size_t i = 0; i < n; ++i) {
    const uint64_t key = uint64_t(spokes[i].other) << 32 | i;
    size_t j = i;
    for (; j > 0 && key < order[j - 1]; --j) order[j] = order[j - 1];
    order[j] = key;
  }
  for (size_t i = 0; i < n;) {
    size_t end = i + 1;
    while (end < n && (order[end] >> 32) == (order[i] >> 32)) ++end;
    if (end - i != 2) {
      for (size_t j = i; j < end; ++j) spokes[uint32_t(order[j])].feature = true;
      i = end;
      continue;
    }
    Spoke& first = spokes[uint32_t(order[i])];
    Spoke& second = spokes[uint32_t(order[i + 1])];
    const uint32_t f = first.face, g = second.face, y = first.other;
    bool feature = !faceMaterials_.empty() && faceMaterials_[f] != faceMaterials_[g];
    if (!cornerUvs_.empty()) {
      feature |= cornerUvs_[cornerOf(f, x)] != cornerUvs_[cornerOf(g, x)];
      feature |= cornerUvs_[cornerOf(f, y)] != cornerUvs_[cornerOf(g, y)];
    }
    first.feature = second.feature = feature;
    i = end;
  }
  return n;
}

int Simplifier::featureEdgeCount(const Spoke* spokes, size_t n) {
  int count = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!spokes[i].feature) continue;
    bool first = true;  // each neighbour once
    for (size_t j = 0; j < i; ++j) first &= spokes[j].other != spokes[i].other;
    count += first;
  }
  return count;
}

int Simplifier::countFeatureEdges(uint32_t x) const {
  if (2 * valence_[x] > kMaxSpokes) return 3;  // a hub this large stays put
  Spoke spokes[kMaxSpokes];
  return featureEdgeCount(spokes, featureSpokes(x, spokes));
}

// The fan of x into fan_, optionally after the virtual collapse `virt` (whose removed faces
// are given); x == virt->keep gathers the merged fan.
size_t Simplifier::gatherFan(uint32_t x, const Collapse* virt, const uint32_t* removedFaces, size_t removedCount) {
  size_t n = 0;
  auto addFaces = [&](uint32_t v) {
    for (uint32_t f : facesOf(v)) {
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
        t.vertex[k] = id;
        const Vec3d& p = (virt && id == virt->keep) ? virt->position : positions_[id];
        t.position[k][0] = p.x, t.position[k][1] = p.y, t.position[k][2] = p.z;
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
    for (uint32_t f : facesOf(v)) {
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
    for (uint32_t f : facesOf(v)) {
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
    // Free: the optimum if A is invertible and the point stays within a few edge lengths of the
    // edge (further out, a nearly singular quadric is extrapolating), else the best of the
    // endpoints and the midpoint.
    Vec3d best;
    const Vec3d mid = lerp(pa, pb, 0.5);
    if (!q.optimum(best) || length(best - mid) > kMaxOptimumDistance * length(pb - pa)) {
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
  result.priority = result.cost;
  if (ddem_) {
    const Quadric& qa = quadrics_[a];
    const Quadric& qb = quadrics_[b];
    const double weight = qa.a00 + qa.a11 + qa.a22 + qb.a00 + qb.a11 + qb.a22;
    if (weight > 0) result.priority = result.cost / std::pow(weight, kPriorityWeightPower);
  }
  return result;
}

bool Simplifier::legal(const Collapse& c, SimplifyStats& stats, size_t* removedFaces) {
  const uint32_t r = c.remove, k = c.keep;
  uint32_t shared[3];
  const size_t sharedCount = edgeFaces(r, k, shared);
  *removedFaces = sharedCount;
  if (sharedCount < 1 || sharedCount > 2) return ++stats.refusedTopology, false;
  // Link condition: the common neighbours are exactly the opposite vertices of the edge's faces.
  uint32_t opposite[2] = {kNone, kNone};
  for (size_t i = 0; i < sharedCount; ++i) {
    for (uint32_t w : tris_[shared[i]]) {
      if (w != r && w != k) opposite[i] = w;
    }
  }
  if (sharedCount == 2 && opposite[0] == opposite[1]) return ++stats.refusedTopology, false;
  size_t common = 0;
  if (valence_[r] <= 32 && valence_[k] <= 32) {
    // Small fans (nearly all): compare the neighbour lists directly, touching no other memory.
    uint32_t ringR[64], commons[64];
    size_t nR = 0, nCommon = 0;
    for (uint32_t f : facesOf(r)) {
      for (uint32_t w : tris_[f]) {
        if (w != r && w != k) ringR[nR++] = w;
      }
    }
    for (uint32_t f : facesOf(k)) {
      for (uint32_t w : tris_[f]) {
        if (w == r || w == k || std::find(ringR, ringR + nR, w) == ringR + nR) continue;
        if (std::find(commons, commons + nCommon, w) == commons + nCommon) commons[nCommon++] = w;
      }
    }
    common = nCommon;
  } else {
    const uint32_t s1 = ++stampCounter_;
    for (uint32_t f : facesOf(r)) {
      for (uint32_t w : tris_[f]) stamp_[w] = s1;
    }
    const uint32_t s2 = ++stampCounter_;
    for (uint32_t f : facesOf(k)) {
      for (uint32_t w : tris_[f]) {
        if (w == r || w == k || stamp_[w] != s1) continue;
        stamp_[w] = s2;
        ++common;
      }
    }
  }
  if (common != sharedCount) return ++stats.refusedTopology, false;
  // A tetrahedron (or a lone triangle / pair) would collapse to nothing or to a doubled face.
  if (sharedCount == 2 && valence_[r] == 3 && valence_[k] == 3) return ++stats.refusedTopology, false;
  if (valence_[r] + valence_[k] <= 2 * sharedCount) return ++stats.refusedTopology, false;
  // Per-corner UVs: every surviving corner of `remove` must map to a UV of `keep` on its side.
  if (!cornerUvs_.empty() && c.atKeep) {
    for (uint32_t f : facesOf(r)) {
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
    for (uint32_t f : facesOf(v)) {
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
    for (uint32_t j = 0; j < 3; ++j) unlinkCorner(tris_[f][j], 3 * f + j);
  }
  for (uint32_t f : facesOf(r)) {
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
  }
  // Splice r's corners in front of k's.
  if (firstCorner_[r] != kNone) {
    uint32_t last = firstCorner_[r];
    while (nextCorner_[last] != kNone) last = nextCorner_[last];
    nextCorner_[last] = firstCorner_[k];
    firstCorner_[k] = firstCorner_[r];
  }
  valence_[k] += valence_[r];
  firstCorner_[r] = kNone;
  valence_[r] = 0;
  versions_[r] = kNone;
  positions_[k] = c.position;
  quadrics_[k] += quadrics_[r];
  const float t = float(c.t);
  if (!vertexNormals_.empty()) vertexNormals_[k] = vertexNormals_[r] * (1.0f - t) + vertexNormals_[k] * t;
  // t lies in [0, 1], so colours stay convex combinations of the input's.
  if (!vertexColors_.empty()) vertexColors_[k] = vertexColors_[r] * (1.0f - t) + vertexColors_[k] * t;
  if (!vertexUvs_.empty()) {
    const Vec2f a = vertexUvs_[r], b = vertexUvs_[k];
    vertexUvs_[k] = {a.x * (1.0f - t) + b.x * t, a.y * (1.0f - t) + b.y * t};
  }
  if (!cornerUvs_.empty() && !c.atKeep && uvFrom[0] != kNone) {
    // Both endpoints free of seams: one UV each, interpolated into a new value.
    const Vec2f a = uvValues_[uvFrom[0]], b = uvValues_[uvTo[0]];
    const uint32_t index = uint32_t(uvValues_.size());
    uvValues_.push_back({a.x * (1.0f - t) + b.x * t, a.y * (1.0f - t) + b.y * t});
    for (uint32_t f : facesOf(k)) cornerUvs_[cornerOf(f, k)] = index;
  }
  ++versions_[k];
  ++collapses_;

  // Refresh the cached per-vertex state of the new vertex and its ring.
  const uint32_t s = ++stampCounter_;
  stamp_[k] = s;
  std::vector<uint32_t>& ring = ringScratch_;
  ring.clear();
  ring.push_back(k);
  for (uint32_t f : facesOf(k)) {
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
    if (nearFeature && w != k) {
      const uint8_t count = uint8_t(std::min(countFeatureEdges(w), 255));
      if (count != featureCount_[w]) {  // its collapses follow other rules now: re-cost them
        featureCount_[w] = count;
        ++versions_[w];
      }
    } else if (nearFeature) {
      featureCount_[w] = uint8_t(std::min(countFeatureEdges(w), 255));
    }
    if (curvatureOn_) {
      const size_t n = gatherFan(w, nullptr, nullptr, 0);
      curvature_[w] = fanIntegralCurvature(w, fan_.data(), n);
    }
  }
  // The new vertex's edges were costed before it existed (its version is bumped, so their
  // entries are stale): the greedy schedule pushes them anew, the passes re-cost them next pass.
  if (greedy_) {
    for (size_t i = 1; i < ring.size(); ++i) {
      const Collapse e = evaluate(k, ring[i]);
      if (e.legal) pushCandidate(e, k, ring[i]);
    }
    // The ring's fans changed: collapses refused there earlier get another chance (each edge
    // once, from the face where it runs w → z). Without this the heap forgets them until it runs
    // dry, and takes costlier collapses meanwhile: on a chamfered box whose creases cut through
    // its triangles, cost-0 collapses on the flat faces that a needle or flip refused early were
    // lost, DDEM's exact phase ended at 662 faces instead of ~460, and every later count paid.
    for (size_t i = 1; i < ring.size(); ++i) {
      const uint32_t w = ring[i];
      if (!refused_[w]) continue;
      refused_[w] = false;
      for (uint32_t f : facesOf(w)) {
        const auto& face = tris_[f];
        const uint32_t z = face[(cornerOf(f, w) - 3 * f + 1) % 3];
        if (z == k) continue;
        const Collapse e = evaluate(w, z);
        if (e.legal) pushCandidate(e, w, z);
      }
    }
  }
}

void Simplifier::unlinkCorner(uint32_t v, uint32_t corner) {
  uint32_t* link = &firstCorner_[v];
  while (*link != kNone && *link != corner) link = &nextCorner_[*link];
  if (*link == corner) *link = nextCorner_[corner], --valence_[v];
}

void Simplifier::collectCandidates(bool sorted) {
  candidates_.clear();
  // Every edge once: from the face where it runs a → b with a < b, or from its only face. QEM
  // costs depend on nothing a collapse writes, so they are evaluated in parallel, in fixed face
  // blocks concatenated in order (the heap, and so the result, is the same for any thread count).
  auto collect = [&](uint32_t begin, uint32_t end, detail::LargeVector<HeapEntry>& out) {
    for (uint32_t f = begin; f < end; ++f) {
      if (faceRemoved_[f]) continue;
      for (int j = 0; j < 3; ++j) {
        const uint32_t a = tris_[f][j], b = tris_[f][(j + 1) % 3];
        if (a > b) {
          // Away from boundaries every edge has its twin b → a, which emits it.
          if (featureCount_[a] == 0 || featureCount_[b] == 0) continue;
          bool twin = false;
          for (uint32_t g : facesOf(a)) {
            const auto& t = tris_[g];
            for (int i = 0; i < 3; ++i) twin |= t[i] == b && t[(i + 1) % 3] == a;
          }
          if (twin) continue;
        }
        const Collapse e = evaluate(a, b);
        if (e.legal) out.push_back(entryFor(e, a, b));
      }
    }
  };
  const uint32_t faces = uint32_t(tris_.size());
  if (ddem_ || faces < 65536) {
    collect(0, faces, candidates_);
  } else {
    constexpr uint32_t kBlocks = 64;
    std::vector<detail::LargeVector<HeapEntry>>& blocks = candidateBlocks_;  // kept: their pages stay mapped
    blocks.resize(kBlocks);
    for (auto& b : blocks) b.clear();
    tbb::parallel_for(uint32_t(0), kBlocks, [&](uint32_t i) {
      collect(uint32_t(uint64_t(faces) * i / kBlocks), uint32_t(uint64_t(faces) * (i + 1) / kBlocks), blocks[i]);
    });
    size_t total = 0;
    for (const auto& b : blocks) total += b.size();
    candidates_.reserve(total);
    for (const auto& b : blocks) candidates_.insert(candidates_.end(), b.begin(), b.end());
  }
  // Ties in cost go by vertex ids, so the order (and the result) is the same for any thread count.
  if (sorted) sortByCost(candidates_, sortScratch_);
}

// Takes collapse c if it is legal and does not overshoot the target; false otherwise.
bool Simplifier::take(const Collapse& c, size_t target, SimplifyStats& stats) {
  size_t removedFaces = 0;
  if (!legal(c, stats, &removedFaces) || faceCount_ < target + removedFaces) return false;
  apply(c);
  stats.maxCost = std::max(stats.maxCost, relativeError(c));
  return true;
}

// QEM: a collapse's cost depends only on its endpoints, so collapses are taken in passes over
// all edges sorted by cost (as meshoptimizer does): in one pass, an edge whose endpoint went or
// moved is left for the next, so each cost taken is exact; the order within a pass is that of
// costs at its start. This pass takes the cheapest collapses up to 1.5 × the cost of the one that
// would reach the target if all before it succeeded; once one is taken, that bound holds.
void Simplifier::runPasses(size_t target, double maxError, SimplifyStats& stats) {
  while (faceCount_ > target) {
    collectCandidates(true);
    if (candidates_.empty()) return;
    const size_t goal = std::min(candidates_.size() - 1, (faceCount_ - target) / 2);
    const float bound = 1.5f * candidates_[goal].cost;
    const size_t before = collapses_;
    const size_t count = candidates_.size();
    for (size_t i = 0; i < count; ++i) {
      // Candidates come in cost order, scattered over the mesh: nearly every first touch of an
      // edge's vertices and faces is a cache miss, so they are fetched ahead, in two steps (the
      // vertex records, then the faces their corner lists start at).
      if (i + 16 < count) {
        const HeapEntry& ahead = candidates_[i + 16];
        __builtin_prefetch(&versions_[ahead.a]);
        __builtin_prefetch(&versions_[ahead.b]);
        __builtin_prefetch(&firstCorner_[ahead.a]);
        __builtin_prefetch(&firstCorner_[ahead.b]);
        __builtin_prefetch(&quadrics_[ahead.a]);
        __builtin_prefetch(&quadrics_[ahead.b]);
        __builtin_prefetch(&positions_[ahead.a]);
        __builtin_prefetch(&positions_[ahead.b]);
      }
      if (i + 8 < count) {
        const HeapEntry& ahead = candidates_[i + 8];
        const uint32_t corner = firstCorner_[ahead.a];
        if (corner != kNone) {
          __builtin_prefetch(&tris_[corner / 3]);
          __builtin_prefetch(&nextCorner_[corner]);
        }
      }
      const HeapEntry& entry = candidates_[i];
      if (faceCount_ <= target) break;
      if (entry.cost > bound && collapses_ > before) break;
      if (!current(entry)) continue;  // an endpoint went or moved in this pass
      const Collapse c = evaluate(entry.a, entry.b);
      if (!c.legal) continue;
      if (relativeError(c) > maxError) return;
      take(c, target, stats);
    }
    if (collapses_ == before) return;
  }
}

// DDEM: a collapse's cost also depends on the faces around its edge, which every collapse
// nearby changes, so collapses are taken strictly cheapest first from a heap, and each collapse
// pushes its new vertex's edges with their new costs. Entries are invalidated lazily (versions);
// one whose cell changed since it was pushed goes back in at its new cost. When the heap runs
// dry before the target, it is refilled once per round from all remaining edges (collapses
// refused earlier may have become legal).
void Simplifier::runGreedy(size_t target, double maxError, SimplifyStats& stats) {
  greedy_ = true;
  refused_.assign(positions_.size(), false);
  size_t collapsesAtFill = 0;
  bool first = true;
  while (faceCount_ > target) {
    if (candidates_.empty()) {
      if (!first && collapses_ == collapsesAtFill) return;
      first = false;
      collapsesAtFill = collapses_;
      collectCandidates(false);
      std::make_heap(candidates_.begin(), candidates_.end(), LaterCandidate());
      compactAt_ = candidates_.size() + candidates_.size() / 16 + 1024;
      if (candidates_.empty()) return;
    }
    // Every collapse leaves its endpoints' entries stale; once the heap exceeds 2 entries per
    // face (a closed mesh has 1.5 edges per face) they go in one linear pass rather than being
    // popped one by one; compactAt_ (the last compacted size + 1/16) keeps that amortised O(1)
    // per push where most entries are live, e.g. on meshes with many boundary edges.
    if (candidates_.size() > std::max(2 * faceCount_, compactAt_)) {
      candidates_.erase(std::remove_if(candidates_.begin(), candidates_.end(), [&](const HeapEntry& e) { return !current(e); }),
                        candidates_.end());
      std::make_heap(candidates_.begin(), candidates_.end(), LaterCandidate());
      compactAt_ = candidates_.size() + candidates_.size() / 16 + 1024;
    }
    std::pop_heap(candidates_.begin(), candidates_.end(), LaterCandidate());
    const HeapEntry entry = candidates_.back();
    candidates_.pop_back();
    if (!current(entry)) continue;
    const Collapse c = evaluate(entry.a, entry.b);
    if (!c.legal) continue;
    if (float(c.priority) > entry.cost * (1.0f + 1e-6f) + float(kCostNoise * diagonal_ * diagonal_)) {
      pushCandidate(c, entry.a, entry.b);
      continue;
    }
    if (relativeError(c) > maxError) return;
    if (!take(c, target, stats)) refused_[entry.a] = true, refused_[entry.b] = true;
  }
}

void Simplifier::pushCandidate(const Collapse& c, uint32_t a, uint32_t b) {
  candidates_.push_back(entryFor(c, a, b));
  std::push_heap(candidates_.begin(), candidates_.end(), LaterCandidate());
}

PolygonMesh Simplifier::run(SimplifyStats& stats) {
  size_t target = 0;
  double maxError = std::numeric_limits<double>::infinity();
  if (options_.targetFaces > 0) target = options_.targetFaces;
  if (!std::isnan(options_.ratio)) target = size_t(std::llround(options_.ratio * double(facesIn_)));
  if (!std::isnan(options_.maxError)) maxError = options_.maxError;

  stats.facesIn = facesIn_;
  if (ddem_) {
    runGreedy(target, maxError, stats);
  } else {
    runPasses(target, maxError, stats);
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
        if (!vertexColors_.empty()) out.colors.values.push_back(vertexColors_[v]);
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
    for (int k = 0; k < 3; ++k) {
      t.vertex[k] = idx[k];
      const Vec3f& p = triangles.positions[idx[k]];
      t.position[k][0] = p.x, t.position[k][1] = p.y, t.position[k][2] = p.z;
    }
    fan.push_back(t);
  }
  return fanAbsolutePrincipalCurvatureSum(vertex, fan.data(), fan.size());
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
  requireModerateVertexDegree(mesh, "simplify", source);
  SimplifyStats local;
  if (stats) *stats = SimplifyStats{};
  Simplifier simplifier(mesh, options, source);
  PolygonMesh out = simplifier.run(stats ? *stats : local);
  return out;
}

}  // namespace geri
