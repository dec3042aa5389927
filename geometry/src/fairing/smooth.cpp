// Laplacian, cotangent and Taubin λ|μ smoothing (see smooth.h).
//
// Every step is a Jacobi step: new positions from old ones, vertex by vertex, each vertex's sum
// taken in the order of its neighbour row, so the result is the same on any number of threads.
// The one-ring rows (VertexAdjacency) are built once; a step is one pass over them.
#include "geri/geometry/smooth.h"

#include "common/huge_page_allocator.h"
#include "common/vec3d.h"
#include "mesh/vertex_adjacency.h"

#include "geri/core/error.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>

namespace geri {

namespace {

using detail::LargeVector;
using detail::Vec3d;

// Cotangents beyond cot 1° (a sliver's near-zero angle) are clamped: one such triangle would
// otherwise outweigh the rest of the ring by orders of magnitude.
const double kMaxCotangent = 1.0 / std::tan(M_PI / 180.0);

constexpr size_t kVertexGrain = 4096;

[[noreturn]] void fail(const std::string& source, const std::string& element, const std::string& problem) {
  throw InputError(SourceLocation{source, 0, 0, element}, problem);
}

// Each number against its declaration, then Taubin's rule between λ and μ (the parser checks
// the same, and its other rules between options).
void checkOptions(const SmoothOptions& options, const std::string& source) {
  forEachOption(options, [&](const OpOption& option, const auto& member) {
    using T = std::decay_t<decltype(member)>;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      const double v = double(member);
      if (std::is_floating_point_v<T> && std::isnan(v) && option.unset) return;  // not given
      if (!option.accepts(v))
        fail(source, option.key,
             std::string(option.key) + " " + OpOption::format(v) + " is out of range; expected " + option.rangeText());
    }
  });
  if (options.method == SmoothMethod::Taubin && !taubinMuAccepted(options))
    fail(source, "mu", "mu " + OpOption::format(options.mu) + " is out of range; " + taubinMuRangeText(options));
}

enum class VertexRole : uint8_t { Free, Fixed, Boundary };  // Boundary: moves along the boundary only

// The one-ring rows, with for each row entry (a "slot": vertex v's edge to a neighbour) how many
// faces hold that edge, and for each face corner the slots of its edges to the next and the
// previous vertex of the face (~0 for a degenerate corner).
struct SmoothingRings {
  detail::VertexAdjacency adjacency;
  LargeVector<uint8_t> slotFaces;
  LargeVector<uint32_t> cornerNextSlot, cornerPrevSlot;
  LargeVector<VertexRole> roles;
  size_t fixedBoundary = 0, fixedCrease = 0;
};

constexpr uint32_t kNoSlot = ~0u;

uint32_t slotOf(const detail::VertexAdjacency& a, uint32_t v, uint32_t w) {
  const uint32_t* begin = a.neighboursBegin(v);
  const uint32_t* end = a.neighboursEnd(v);
  const uint32_t* it = std::lower_bound(begin, end, w);
  return uint32_t(it - a.neighbours.data());
}

// Newell's normal of each face, unit length (zero for a face of no area).
LargeVector<Vec3d> faceNormals(const PolygonMesh& mesh, const LargeVector<uint32_t>& faceStart) {
  LargeVector<Vec3d> normals(mesh.faceCount());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.faceCount(), 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t f = r.begin(); f < r.end(); ++f) {
      Vec3d n;
      const uint32_t start = faceStart[f], size = mesh.faceSizes[f];
      for (uint32_t k = 0; k < size; ++k) {
        const Vec3d p(mesh.positions[mesh.faceIndices[start + k]]);
        const Vec3d q(mesh.positions[mesh.faceIndices[start + (k + 1) % size]]);
        n += cross(p, q);
      }
      normals[f] = detail::normalizedOrZero(n);
    }
  });
  return normals;
}

SmoothingRings buildRings(const PolygonMesh& mesh, const SmoothOptions& options) {
  SmoothingRings rings;
  rings.adjacency = detail::polygonAdjacency(mesh, detail::AdjacencyRows::CornersAndNeighbours);
  const detail::VertexAdjacency& a = rings.adjacency;
  const size_t vertexCount = mesh.positions.size();

  LargeVector<uint32_t> faceStart(mesh.faceCount() + 1);
  LargeVector<uint32_t> cornerFace(mesh.cornerCount());
  faceStart[0] = 0;
  for (size_t f = 0; f < mesh.faceCount(); ++f) {
    faceStart[f + 1] = faceStart[f] + mesh.faceSizes[f];
    std::fill(cornerFace.begin() + faceStart[f], cornerFace.begin() + faceStart[f + 1], uint32_t(f));
  }
  const double creaseAngle = std::isnan(options.creaseAngle) ? kDefaultSmoothCreaseAngle : options.creaseAngle;
  const double creaseCosine = std::cos(creaseAngle * M_PI / 180.0);
  LargeVector<Vec3d> normals;
  if (options.keepCreases) normals = faceNormals(mesh, faceStart);

  rings.slotFaces.assign(a.neighbours.size(), 0);
  rings.cornerNextSlot.resize(mesh.cornerCount());
  rings.cornerPrevSlot.resize(mesh.cornerCount());
  rings.roles.resize(vertexCount);
  // The first face found on each slot, for the crease test when the second comes.
  LargeVector<uint32_t> slotFirstFace(a.neighbours.size());
  LargeVector<uint8_t> boundary(vertexCount), crease(vertexCount);

  // Each vertex writes only its own slots and corners, so the vertices run in parallel.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, kVertexGrain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t vi = r.begin(); vi < r.end(); ++vi) {
      const uint32_t v = uint32_t(vi);
      bool onCrease = false;
      auto addFace = [&](uint32_t slot, uint32_t f) {
        uint8_t& count = rings.slotFaces[slot];
        if (count == 0) {
          slotFirstFace[slot] = f;
        } else if (options.keepCreases) {
          const Vec3d& n0 = normals[slotFirstFace[slot]];
          const Vec3d& n1 = normals[f];
          // A face of no area has no normal and makes no crease.
          if (dot(n0, n0) > 0 && dot(n1, n1) > 0 && dot(n0, n1) < creaseCosine) onCrease = true;
        }
        if (count < 255) ++count;
      };
      for (const uint32_t* c = a.cornersBegin(v); c != a.cornersEnd(v); ++c) {
        const uint32_t f = cornerFace[*c], start = faceStart[f], size = mesh.faceSizes[f];
        const uint32_t k = *c - start;
        const uint32_t next = mesh.faceIndices[start + (k + 1) % size];
        const uint32_t prev = mesh.faceIndices[start + (k + size - 1) % size];
        if (next == v || prev == v || next == prev) {  // degenerate: not in the rows either
          rings.cornerNextSlot[*c] = rings.cornerPrevSlot[*c] = kNoSlot;
          continue;
        }
        const uint32_t nextSlot = slotOf(a, v, next), prevSlot = slotOf(a, v, prev);
        rings.cornerNextSlot[*c] = nextSlot;
        rings.cornerPrevSlot[*c] = prevSlot;
        addFace(nextSlot, f);
        addFace(prevSlot, f);
      }
      bool onBoundary = false;
      for (uint32_t s = a.neighbourStart[v]; s < a.neighbourStart[v + 1]; ++s)
        if (rings.slotFaces[s] != 2) onBoundary = true;
      boundary[v] = onBoundary;
      crease[v] = onCrease;
      VertexRole role = VertexRole::Free;
      if (onBoundary) role = options.keepBoundary ? VertexRole::Fixed : VertexRole::Boundary;
      if (onCrease && options.keepCreases) role = VertexRole::Fixed;
      if (a.neighbourCount(v) == 0) role = VertexRole::Fixed;  // an isolated vertex has nothing to move toward
      rings.roles[v] = role;
    }
  });
  for (size_t v = 0; v < vertexCount; ++v) {
    if (rings.roles[v] != VertexRole::Fixed || a.neighbourCount(uint32_t(v)) == 0) continue;
    if (boundary[v] && options.keepBoundary) ++rings.fixedBoundary;
    else if (crease[v]) ++rings.fixedCrease;
  }
  return rings;
}

// The cotangent of each triangle corner's angle, clamped to ±kMaxCotangent (0 where an edge of
// the corner has no length).
void cornerCotangents(const PolygonMesh& mesh, const std::vector<Vec3f>& positions, LargeVector<double>& cotangents) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.faceCount(), 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t < r.end(); ++t) {
      const Vec3d p[3] = {Vec3d(positions[mesh.faceIndices[3 * t]]), Vec3d(positions[mesh.faceIndices[3 * t + 1]]),
                          Vec3d(positions[mesh.faceIndices[3 * t + 2]])};
      for (int j = 0; j < 3; ++j) {
        const Vec3d u = p[(j + 1) % 3] - p[j], w = p[(j + 2) % 3] - p[j];
        const double cosine = dot(u, w), sine = length(cross(u, w));
        double cotangent = 0;
        if (dot(u, u) > 0 && dot(w, w) > 0)
          cotangent = sine > std::abs(cosine) / kMaxCotangent ? cosine / sine : std::copysign(kMaxCotangent, cosine);
        cotangents[3 * t + j] = cotangent;
      }
    }
  });
}

enum class Weighting { Uniform, Cotan };

// One Jacobi step: to[v] = from[v] + step·L(from)[v] for every vertex that moves.
class Smoother {
 public:
  Smoother(const PolygonMesh& mesh, const SmoothingRings& rings) : mesh_(mesh), rings_(rings) {}

  void step(const std::vector<Vec3f>& from, std::vector<Vec3f>& to, double step, Weighting weighting) {
    const detail::VertexAdjacency& a = rings_.adjacency;
    if (weighting == Weighting::Cotan) {
      cotangents_.resize(mesh_.cornerCount());
      slotWeights_.resize(a.neighbours.size());
      cornerCotangents(mesh_, from, cotangents_);
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, from.size(), kVertexGrain), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t vi = r.begin(); vi < r.end(); ++vi) {
        const uint32_t v = uint32_t(vi);
        const VertexRole role = rings_.roles[v];
        if (role == VertexRole::Fixed) {
          to[v] = from[v];
          continue;
        }
        const Vec3d x(from[v]);
        Vec3d target;
        const bool weighted = role == VertexRole::Free && weighting == Weighting::Cotan && cotanTarget(v, from, target);
        if (!weighted) {
          // The uniform mean of the neighbours (on a boundary, of the boundary neighbours).
          Vec3d sum;
          uint32_t count = 0;
          for (uint32_t s = a.neighbourStart[v]; s < a.neighbourStart[v + 1]; ++s) {
            if (role == VertexRole::Boundary && rings_.slotFaces[s] != 1) continue;
            sum += Vec3d(from[a.neighbours[s]]);
            ++count;
          }
          target = count ? sum * (1.0 / count) : x;
        }
        to[v] = detail::toVec3f(x + (target - x) * step);
      }
    });
  }

 private:
  // The cotangent-weighted mean of v's neighbours, Σ w·x / Σ w with w = max(0, ½(cot α + cot β));
  // false when every weight is 0.
  bool cotanTarget(uint32_t v, const std::vector<Vec3f>& from, Vec3d& target) {
    const detail::VertexAdjacency& a = rings_.adjacency;
    const uint32_t begin = a.neighbourStart[v], end = a.neighbourStart[v + 1];
    std::fill(slotWeights_.begin() + begin, slotWeights_.begin() + end, 0.0);
    for (const uint32_t* c = a.cornersBegin(v); c != a.cornersEnd(v); ++c) {
      if (rings_.cornerNextSlot[*c] == kNoSlot) continue;
      const uint32_t t = *c / 3, j = *c % 3;
      // The edge to the next vertex is opposite the previous corner, and the other way round.
      slotWeights_[rings_.cornerNextSlot[*c]] += 0.5 * cotangents_[3 * t + (j + 2) % 3];
      slotWeights_[rings_.cornerPrevSlot[*c]] += 0.5 * cotangents_[3 * t + (j + 1) % 3];
    }
    Vec3d sum;
    double total = 0;
    for (uint32_t s = begin; s < end; ++s) {
      const double w = std::max(0.0, slotWeights_[s]);
      sum += Vec3d(from[a.neighbours[s]]) * w;
      total += w;
    }
    if (!(total > 0)) return false;
    target = sum * (1.0 / total);
    return true;
  }

  const PolygonMesh& mesh_;
  const SmoothingRings& rings_;
  LargeVector<double> cotangents_;   // per corner
  LargeVector<double> slotWeights_;  // per row entry; each vertex writes its own
};

}  // namespace

PolygonMesh smooth(const PolygonMesh& mesh, const SmoothOptions& options, const std::string& source,
                   SmoothStats* stats) {
  checkOptions(options, source);
  const bool taubin = options.method == SmoothMethod::Taubin;
  const Weighting weighting =
      options.method == SmoothMethod::Cotan || (taubin && options.weights == SmoothWeights::Cotan) ? Weighting::Cotan
                                                                                                      : Weighting::Uniform;
  if (weighting == Weighting::Cotan)
    for (size_t f = 0; f < mesh.faceCount(); ++f)
      if (mesh.faceSizes[f] != 3)
        fail(source, "face " + std::to_string(f),
             "cotangent weights need triangles; this face has " + std::to_string(mesh.faceSizes[f]) +
                 " corners (use the uniform weights, or triangulate the mesh first)");
  const double mu = taubinMu(options);

  PolygonMesh result = mesh;
  result.normals.clear();
  result.vertexAttributes.clear();
  if (mesh.positions.empty()) return result;

  const SmoothingRings rings = buildRings(mesh, options);
  Smoother smoother(mesh, rings);
  std::vector<Vec3f> other(mesh.positions.size());
  for (int i = 0; i < options.iterations; ++i) {
    smoother.step(result.positions, other, options.lambda, weighting);
    result.positions.swap(other);
    if (taubin) {
      smoother.step(result.positions, other, mu, weighting);
      result.positions.swap(other);
    }
  }
  if (stats) {
    stats->fixedBoundary = rings.fixedBoundary;
    stats->fixedCrease = rings.fixedCrease;
    stats->mu = taubin ? mu : 0;
  }
  return result;
}

}  // namespace geri
