// Declarations private to the curvature estimators (curvature*.cpp), exposed for their tests:
// the mesh adjacency and per-corner geometry every estimator shares, the small dense solvers,
// and the per-face tensor fit of Rusinkiewicz (2004).
#pragma once

#include "geri/geometry/curvature.h"

#include "common/huge_page_allocator.h"
#include "common/vec3d.h"

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace geri::curvature_detail {

// The shared double-precision vector (vec3d.h), by the names this code has always used.
using detail::Vec3d;
using detail::cross;
using detail::dot;
using detail::length;
using detail::normalizedOrZero;
using detail::toVec3f;

// values.assign(count, value) on memory advised for transparent huge pages: the result's vectors
// are std::vectors (curvature.h), and on the virtual machines measured each first touch of a 4 KiB
// page costs microseconds (see huge_page_allocator.h), paid serially inside assign(). The whole
// 2 MiB pages inside the fresh allocation fault 512 times fewer; the edges stay small pages.
template <class T>
void assignOnHugePages(std::vector<T>& values, size_t count, const T& value) {
  values.clear();
  values.shrink_to_fit();
  values.reserve(count);
  constexpr uintptr_t kHugePage = uintptr_t(2) << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(values.data()) + kHugePage - 1) & ~(kHugePage - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(values.data() + count)) & ~(kHugePage - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only
  values.assign(count, value);
}

// A unit vector perpendicular to the unit vector n (Frisvad-style branch on the largest axis).
Vec3d anyPerpendicular(const Vec3d& n);

// Solves A x = b in place (b becomes x) for a symmetric positive definite n×n matrix A, given by
// its full row-major storage, by an LDLᵀ factorisation (A is overwritten). Returns false, leaving
// b undefined, if a pivot falls below relativePivot times the largest diagonal entry.
template <int n>
bool solveSymmetricPositive(double* a, double* b, double relativePivot = 1e-12) {
  double largest = 0;
  for (int i = 0; i < n; ++i) largest = std::max(largest, std::abs(a[i * n + i]));
  if (!(largest > 0) || !std::isfinite(largest)) return false;
  const double smallest = relativePivot * largest;
  // A = L·D·Lᵀ, column by column: d_j and column j of L from row j's entries left of the
  // diagonal, which are already L's (l_jk stored in place of a_jk) by the time they are read.
  // (Loops unrolled in full: n is at most 14, and with every index a constant the factors stay in
  // registers; the arithmetic, and so every bit of the result, is the same.)
  double rowTimesD[n > 0 ? n : 1];  // l_jk·d_k of the current row j
#pragma GCC unroll 16
  for (int j = 0; j < n; ++j) {
    double d = a[j * n + j];
#pragma GCC unroll 16
    for (int k = 0; k < j; ++k) {
      rowTimesD[k] = a[j * n + k] * a[k * n + k];
      d -= a[j * n + k] * rowTimesD[k];
    }
    if (!(d > smallest)) return false;
    a[j * n + j] = d;
    const double inverse = 1 / d;
#pragma GCC unroll 16
    for (int i = j + 1; i < n; ++i) {
      double s = a[i * n + j];
#pragma GCC unroll 16
      for (int k = 0; k < j; ++k) s -= a[i * n + k] * rowTimesD[k];
      a[i * n + j] = s * inverse;
    }
  }
#pragma GCC unroll 16
  for (int i = 0; i < n; ++i)  // L y = b
#pragma GCC unroll 16
    for (int k = 0; k < i; ++k) b[i] -= a[i * n + k] * b[k];
#pragma GCC unroll 16
  for (int i = 0; i < n; ++i) b[i] /= a[i * n + i];  // D z = y
#pragma GCC unroll 16
  for (int i = n - 1; i >= 0; --i)                   // Lᵀ x = z
#pragma GCC unroll 16
    for (int k = i + 1; k < n; ++k) b[i] -= a[k * n + i] * b[k];
  return true;
}

// The eigen-decomposition of the symmetric 2×2 matrix [[a, b], [b, c]]: k1 ≥ k2, (u, v) the
// unit eigenvector of k1 (that of k2 is (−v, u)).
struct SymmetricEigen2 {
  double k1 = 0, k2 = 0;
  double u = 1, v = 0;
};
SymmetricEigen2 symmetricEigen2(double a, double b, double c);

// Rusinkiewicz (2004), "Estimating curvatures and their derivatives on triangle meshes", §3:
// the symmetric 2×2 tensor [[e, f], [f, g]] that maps each of a face's three edges to the
// difference of the vertex normals along it, in the least-squares sense. edgeU/edgeV are the
// edges in a frame of the face plane, normalU/normalV the normal differences in the same frame.
// Returns false for a degenerate face.
bool fitFaceShapeOperator(const double edgeU[3], const double edgeV[3], const double normalU[3],
                          const double normalV[3], double& e, double& f, double& g);

// The same fit without symmetry: the general 2×2 matrix [[s11, s12], [s21, s22]] mapping the
// edges to the given vector differences (the affine shape operator is not symmetric).
bool fitFaceLinearMap(const double edgeU[3], const double edgeV[3], const double differenceU[3],
                      const double differenceV[3], double s[4]);

// Rusinkiewicz 2004, §3.1: a face's tangent frame (u, v) turned onto a vertex's tangent plane by
// the smallest rotation taking faceNormal to vertexNormal, then read in the vertex frame (p1, p2):
// rotation = [[p1·u', p1·v'], [p2·u', p2·v']], row-major. A tensor T in face coordinates reads
// rotation·T·rotationᵀ in vertex coordinates.
void faceToVertexRotation(const Vec3d& u, const Vec3d& v, const Vec3d& faceNormal, const Vec3d& p1, const Vec3d& p2,
                          const Vec3d& vertexNormal, double rotation[4]);

// A triangle's unit normal (zero if degenerate), area, the cotangents of its corner angles and
// each corner's share of the mixed Voronoi area (Meyer, Desbrun, Schröder & Barr 2003, §3.3).
struct TriangleGeometry {
  Vec3d normal;
  double area = 0;
  double cotangent[3] = {0, 0, 0};
  double cornerArea[3] = {0, 0, 0};
  bool degenerate() const { return !(area > 0); }
};
TriangleGeometry triangleGeometry(const Vec3d& p0, const Vec3d& p1, const Vec3d& p2);

// Adjacency and per-vertex geometry, in double precision, shared by every estimator. Per-triangle
// quantities are recomputed where needed rather than stored: on large meshes, touching fresh
// memory costs more than the arithmetic. Corner c is corner c % 3 of triangle c / 3. Vertex v's
// corners are corners[cornerStart[v] .. cornerStart[v + 1]), its one-ring neighbours
// ring[ringStart[v] .. ringStart[v + 1]), in increasing order.
//
// Its corner and ring rows are built here rather than by mesh/vertex_adjacency.h: here the ring
// sizes come out of the same per-vertex pass as the boundary flags and dihedral sums, and
// building the rows apart costs one more pass of sorting every ring. Measured with
// bench_curvature --sizes 16000 (1 thread, interleaved, 3 pairs): 0.65-0.68 s per million
// vertices for the one-ring set this way, 0.89-0.90 with the shared rows.
struct CurvatureMesh {
  size_t vertexCount = 0, triangleCount = 0;
  const Vec3f* points = nullptr;
  const uint32_t* triangles = nullptr;
  detail::LargeVector<uint32_t> cornerStart, corners;
  detail::LargeVector<uint32_t> ringStart, ring;
  detail::LargeVector<uint8_t> boundary;  // on an edge with only one triangle
  // Per vertex: mixed Voronoi area S, unit normal from the face normals with Max's weights
  // (Max 1999, "Weights for computing vertex normals from facet normals"), angle sum Σα and
  // the integral absolute mean curvature ¼ Σ ‖e‖·|β| over the vertex's manifold edges.
  detail::LargeVector<double> vertexAreas, angleSums, integralAbsMean;
  detail::LargeVector<Vec3d> vertexNormals;
  // Σ ½(cot α_ij + cot β_ij)(x_j − x_i), S times the cotangent Laplacian of the position (Meyer
  // et al. 2003, Eq. 8); only with the angle sums.
  detail::LargeVector<Vec3d> meanCurvatureNormals;

  Vec3d position(uint32_t v) const { return Vec3d(points[v]); }
  TriangleGeometry triangle(size_t t) const {
    const uint32_t* idx = triangles + 3 * t;
    if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) return {};
    return triangleGeometry(position(idx[0]), position(idx[1]), position(idx[2]));
  }
  const uint32_t* ringBegin(uint32_t v) const { return ring.data() + ringStart[v]; }
  const uint32_t* ringEnd(uint32_t v) const { return ring.data() + ringStart[v + 1]; }
  uint32_t ringSize(uint32_t v) const { return ringStart[v + 1] - ringStart[v]; }
};

// Builds the adjacency and geometry, the angle sums, integral absolute mean curvature and mean
// curvature normals only with `integrals` (they are empty otherwise); throws InputError for a triangle list that is not a
// whole number of triangles or that indexes past the positions.
CurvatureMesh buildCurvatureMesh(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& triangles,
                                 bool integrals);

// Scratch for gatherNeighbourhood, one per thread: a vertex is taken once per call because its
// stamp then equals the call's generation.
struct NeighbourhoodScratch {
  detail::LargeVector<uint32_t> stamp;
  uint32_t generation = 0;
};

// The neighbourhood of vertex v within `rings` rings (1, 2, ...), without v itself, ordered by
// ring and then by the mesh's adjacency (so the same for every thread count); the one-ring comes
// first, in increasing vertex order.
void gatherNeighbourhood(const CurvatureMesh& mesh, uint32_t v, int rings, NeighbourhoodScratch& scratch,
                         std::vector<uint32_t>& out);

// Principal curvatures of every vertex: k1 ≥ k2, unit tangent directions, validity and, if asked
// for, the unit normal the frame is built on (outward where the triangles face outward).
struct PrincipalField {
  std::vector<double> k1, k2;
  std::vector<Vec3f> dir1, dir2;
  std::vector<Vec3d> normal;
  std::vector<uint8_t> valid;
  // Every field sized for `vertexCount` vertices (normal only when asked for).
  void resize(size_t vertexCount, bool withNormals) {
    assignOnHugePages(k1, vertexCount, 0.0);
    assignOnHugePages(k2, vertexCount, 0.0);
    assignOnHugePages(dir1, vertexCount, Vec3f());
    assignOnHugePages(dir2, vertexCount, Vec3f());
    assignOnHugePages(valid, vertexCount, uint8_t(0));
    if (withNormals) assignOnHugePages(normal, vertexCount, Vec3d());
  }
};

// A least-squares height function over the neighbours of `vertex`, in the frame (t1, t2, n) at it:
// h(u, v) = Σ c_i u^p_i v^q_i over the first `terms` monomials below (quadric 5, cubic 9, quartic
// 14), interpolating the vertex itself. Returns false if the system is singular or a coefficient
// not finite. `powers` is scratch. Defined for terms = 5, 9, 14.
inline constexpr int kQuadricTerms = 5, kCubicTerms = 9, kQuarticTerms = 14;
inline constexpr int kHeightExponentU[kQuarticTerms] = {2, 1, 0, 1, 0, 3, 2, 1, 0, 4, 3, 2, 1, 0};
inline constexpr int kHeightExponentV[kQuarticTerms] = {0, 1, 2, 0, 1, 0, 1, 2, 3, 0, 1, 2, 3, 4};
template <int terms>
bool fitHeight(const CurvatureMesh& mesh, uint32_t vertex, const std::vector<uint32_t>& neighbours, const Vec3d& t1,
               const Vec3d& t2, const Vec3d& n, std::vector<double>& powers, double coefficients[terms]);

PrincipalField principalByTensor(const CurvatureMesh& mesh, bool withNormals);
PrincipalField principalByFit(const CurvatureMesh& mesh, int rings, bool withNormals);

// Affine normal ξ, the affine shape operator's trace/2, determinant and eigenvalues, validity.
struct AffineField {
  std::vector<Vec3d> normal;
  std::vector<double> mean, gaussian, k1, k2;
  std::vector<uint8_t> valid;
  // Every field sized for `vertexCount` vertices, all undefined (zero).
  explicit AffineField(size_t vertexCount)
      : normal(vertexCount), mean(vertexCount), gaussian(vertexCount), k1(vertexCount), k2(vertexCount),
        valid(vertexCount, 0) {}
};

// From the principal estimator's K and normal (`principal` with normals): the co-normal
// construction of Vieira et al. over `rings` rings (curvature_affine.cpp), used with the tensor
// estimator, and the local quartic fit over three rings (curvature_affine_fit.cpp), with the fit.
AffineField affineByConormal(const CurvatureMesh& mesh, const PrincipalField& principal, int rings);
AffineField affineByFit(const CurvatureMesh& mesh, const PrincipalField& principal);

}  // namespace geri::curvature_detail
