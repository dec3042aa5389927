// The adjacency, per-corner geometry and small dense solvers the curvature estimators share.
#include "curvature/curvature_internal.h"

#include "geri/core/error.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <string>
#include <utility>

namespace geri::curvature_detail {

Vec3d anyPerpendicular(const Vec3d& n) {
  // Cross with the axis least aligned with n, so the result is never short.
  const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  const Vec3d axis = ax <= ay && ax <= az ? Vec3d(1, 0, 0) : (ay <= az ? Vec3d(0, 1, 0) : Vec3d(0, 0, 1));
  return normalizedOrZero(cross(n, axis));
}

SymmetricEigen2 symmetricEigen2(double a, double b, double c) {
  SymmetricEigen2 e;
  const double mean = 0.5 * (a + c), half = 0.5 * (a - c);
  const double radius = std::sqrt(half * half + b * b);
  e.k1 = mean + radius;
  e.k2 = mean - radius;
  // The eigenvector of k1 is (radius + half, b) or, equivalently, (b, radius − half); take the
  // longer of the two, which never cancels.
  double u = half >= 0 ? radius + half : b, v = half >= 0 ? b : radius - half;
  const double l = std::sqrt(u * u + v * v);
  if (l > 0) {
    e.u = u / l;
    e.v = v / l;
  }
  return e;
}

bool fitFaceShapeOperator(const double edgeU[3], const double edgeV[3], const double normalU[3],
                          const double normalV[3], double& e, double& f, double& g) {
  // Each edge (u, v) gives two equations: e·u + f·v = Δn_u and f·u + g·v = Δn_v. Normal equations:
  double m[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, rhs[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    const double u = edgeU[i], v = edgeV[i];
    m[0] += u * u;
    m[1] += u * v;
    m[4] += u * u + v * v;
    m[5] += u * v;
    m[8] += v * v;
    rhs[0] += u * normalU[i];
    rhs[1] += v * normalU[i] + u * normalV[i];
    rhs[2] += v * normalV[i];
  }
  m[3] = m[1];
  m[7] = m[5];
  if (!solveSymmetricPositive<3>(m, rhs)) return false;
  e = rhs[0];
  f = rhs[1];
  g = rhs[2];
  return true;
}

bool fitFaceLinearMap(const double edgeU[3], const double edgeV[3], const double differenceU[3],
                      const double differenceV[3], double s[4]) {
  // Rows (s11, s12) and (s21, s22) are two independent least-squares fits with the same matrix.
  double m[4] = {0, 0, 0, 0}, rowU[2] = {0, 0}, rowV[2] = {0, 0};
  for (int i = 0; i < 3; ++i) {
    const double u = edgeU[i], v = edgeV[i];
    m[0] += u * u;
    m[1] += u * v;
    m[3] += v * v;
    rowU[0] += u * differenceU[i];
    rowU[1] += v * differenceU[i];
    rowV[0] += u * differenceV[i];
    rowV[1] += v * differenceV[i];
  }
  m[2] = m[1];
  double copy[4] = {m[0], m[1], m[2], m[3]};
  if (!solveSymmetricPositive<2>(m, rowU) || !solveSymmetricPositive<2>(copy, rowV)) return false;
  s[0] = rowU[0];
  s[1] = rowU[1];
  s[2] = rowV[0];
  s[3] = rowV[1];
  return true;
}

TriangleGeometry triangleGeometry(const Vec3d& p0, const Vec3d& p1, const Vec3d& p2) {
  TriangleGeometry g;
  const Vec3d p[3] = {p0, p1, p2};
  const Vec3d n = cross(p1 - p0, p2 - p0);
  const double twiceArea = length(n);
  if (!(twiceArea > 0) || !std::isfinite(twiceArea)) return g;
  const double inverse = 1 / twiceArea;
  g.normal = n * inverse;
  g.area = 0.5 * twiceArea;
  double squaredOpposite[3];
  bool obtuse = false;
  for (int j = 0; j < 3; ++j) {
    const Vec3d e1 = p[(j + 1) % 3] - p[j], e2 = p[(j + 2) % 3] - p[j];
    const double cosine = dot(e1, e2);
    g.cotangent[j] = cosine * inverse;
    const Vec3d opposite = p[(j + 2) % 3] - p[(j + 1) % 3];
    squaredOpposite[j] = dot(opposite, opposite);
    obtuse = obtuse || cosine < 0;
  }
  for (int j = 0; j < 3; ++j) {
    if (obtuse) {
      // Meyer et al. 2003, Fig. 4: the Voronoi region leaves an obtuse triangle, so half its area
      // goes to the obtuse corner and a quarter to each other one.
      g.cornerArea[j] = g.area * (g.cotangent[j] < 0 ? 0.5 : 0.25);
    } else {
      // Meyer et al. 2003, Eq. 7: ⅛ (|PR|² cot Q + |PQ|² cot R) with Q the next corner and R the
      // previous one; |PR| is the edge opposite Q and |PQ| the one opposite R.
      const int q = (j + 1) % 3, r = (j + 2) % 3;
      g.cornerArea[j] = 0.125 * (squaredOpposite[q] * g.cotangent[q] + squaredOpposite[r] * g.cotangent[r]);
    }
  }
  return g;
}

namespace {

// The angle between unit vectors a and b: 2·asin(‖a − b‖/2), by its series where that is short
// enough to be exact in double precision (the dihedral angles of fine meshes), else by atan2.
double angleBetweenUnit(const Vec3d& a, const Vec3d& b) {
  const double x = 0.5 * length(a - b);
  if (x < 0.03) {
    // asin x = x + x³/6 + 3x⁵/40 + 5x⁷/112 + 35x⁹/1152 + O(x¹¹), the rest below 1e-18·x here.
    const double x2 = x * x;
    return 2 * x * (1 + x2 * (1.0 / 6 + x2 * (3.0 / 40 + x2 * (5.0 / 112 + x2 * (35.0 / 1152)))));
  }
  return std::atan2(length(cross(a, b)), dot(a, b));
}

// The other two vertices of each of v's triangles, as keys neighbour·2³² + local triangle, sorted
// (so by neighbour): a neighbour appearing once is across a boundary edge, twice across a manifold
// edge. One integer per side compares in one instruction, where a pair took two.
inline uint32_t sideNeighbour(uint64_t side) { return uint32_t(side >> 32); }
inline uint32_t sideTriangle(uint64_t side) { return uint32_t(side); }
void edgeSides(const CurvatureMesh& mesh, uint32_t v, std::vector<uint64_t>& sides) {
  sides.clear();
  for (uint32_t i = mesh.cornerStart[v]; i < mesh.cornerStart[v + 1]; ++i) {
    const uint32_t c = mesh.corners[i], t = c / 3, j = c % 3;
    const uint32_t next = mesh.triangles[3 * t + (j + 1) % 3], prev = mesh.triangles[3 * t + (j + 2) % 3];
    if (next == v || prev == v || next == prev) continue;
    const uint64_t local = i - mesh.cornerStart[v];
    sides.push_back(uint64_t(next) << 32 | local);
    sides.push_back(uint64_t(prev) << 32 | local);
  }
  if (sides.size() > 32) {
    std::sort(sides.begin(), sides.end());
    return;
  }
  // Insertion sort: usually a dozen entries.
  for (size_t i = 1; i < sides.size(); ++i) {
    const uint64_t side = sides[i];
    size_t j = i;
    for (; j > 0 && side < sides[j - 1]; --j) sides[j] = sides[j - 1];
    sides[j] = side;
  }
}

}  // namespace

CurvatureMesh buildCurvatureMesh(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& triangles,
                                 bool integrals) {
  if (triangles.size() % 3 != 0)
    throw InputError({}, "curvature: triangle index list of " + std::to_string(triangles.size()) +
                             " entries is not a whole number of triangles");
  const size_t vertexCount = positions.size(), triangleCount = triangles.size() / 3;
  CurvatureMesh mesh;
  mesh.vertexCount = vertexCount;
  mesh.triangleCount = triangleCount;
  mesh.points = positions.data();
  mesh.triangles = triangles.data();

  // Corners by vertex (counting sort, so each vertex's corners stay in triangle order); the
  // counting pass checks the indices.
  mesh.cornerStart.assign(vertexCount + 1, 0);
  for (size_t i = 0; i < triangles.size(); ++i) {
    if (triangles[i] >= vertexCount)
      throw InputError({"", 0, 0, "triangle " + std::to_string(i / 3)},
                       "curvature: vertex index " + std::to_string(triangles[i]) + " is out of range (" +
                           std::to_string(vertexCount) + " vertices)");
    ++mesh.cornerStart[triangles[i] + 1];
  }
  // cornerStart[v + 1] becomes v's start and, as the fill cursor, ends where v + 1 starts.
  uint32_t running = 0;
  for (size_t v = 0; v < vertexCount; ++v) {
    const uint32_t count = mesh.cornerStart[v + 1];
    mesh.cornerStart[v + 1] = running;
    running += count;
  }
  mesh.corners.resize(triangles.size());
  for (size_t c = 0; c < triangles.size(); ++c) mesh.corners[mesh.cornerStart[triangles[c] + 1]++] = uint32_t(c);

  // Pass 1: ring sizes, boundary, area, normal and (if asked for) angle sum and dihedral sum.
  mesh.ringStart.resize(vertexCount + 1);
  mesh.ringStart[0] = 0;
  mesh.boundary.resize(vertexCount);
  mesh.vertexAreas.resize(vertexCount);
  mesh.vertexNormals.resize(vertexCount);
  if (integrals) {
    mesh.angleSums.resize(vertexCount);
    mesh.integralAbsMean.resize(vertexCount);
    mesh.meanCurvatureNormals.resize(vertexCount);
  }
  // Each vertex's ring is written in this pass to room for two neighbours per corner (its most),
  // then packed once the sizes are known: sorting the sides again costs more than the copy.
  detail::LargeVector<uint32_t> roomyRing(mesh.corners.size() * 2);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, 1024), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<uint64_t> sides;
    std::vector<Vec3d> faceNormals;
    for (size_t vi = r.begin(); vi < r.end(); ++vi) {
      const uint32_t v = uint32_t(vi);
      const Vec3d x = mesh.position(v);
      Vec3d normal, laplacian;
      double area = 0;
      // Σα as the argument of Π (cos α, sin α), counting the half-turns: one atan2 per vertex.
      double turnRe = 1, turnIm = 0;
      int turns = 0;
      faceNormals.clear();
      for (uint32_t i = mesh.cornerStart[v]; i < mesh.cornerStart[v + 1]; ++i) {
        const uint32_t c = mesh.corners[i], t = c / 3, j = c % 3;
        const TriangleGeometry g = mesh.triangle(t);
        faceNormals.push_back(g.normal);
        if (g.degenerate()) continue;
        const uint32_t next = triangles[3 * t + (j + 1) % 3], prev = triangles[3 * t + (j + 2) % 3];
        const Vec3d e1 = mesh.position(next) - x, e2 = mesh.position(prev) - x;
        area += g.cornerArea[j];
        const double l = dot(e1, e1) * dot(e2, e2);
        normal += g.normal * (2 * g.area / l);  // e1 × e2 / (|e1|²|e2|²)
        if (integrals) {
          const double inverse = 1 / std::sqrt(l), cosine = dot(e1, e2) * inverse, sine = 2 * g.area * inverse;
          const double re = turnRe * cosine - turnIm * sine, im = turnRe * sine + turnIm * cosine;
          if (turnIm >= 0 && im < 0) ++turns;  // each α < π, so only this crossing of −1 wraps
          turnRe = re;
          turnIm = im;
          // Σ ½(cot α + cot β)(x_j − x_i): the edge to the next corner is opposite the previous one.
          laplacian += e1 * (0.5 * g.cotangent[(j + 2) % 3]) + e2 * (0.5 * g.cotangent[(j + 1) % 3]);
        }
      }
      edgeSides(mesh, v, sides);
      uint32_t count = 0;
      bool boundary = false;
      double absMean = 0;
      uint32_t* ringOut = roomyRing.data() + 2 * size_t(mesh.cornerStart[v]);
      for (size_t i = 0; i < sides.size();) {
        const uint32_t neighbour = sideNeighbour(sides[i]);
        size_t j = i + 1;
        while (j < sides.size() && sideNeighbour(sides[j]) == neighbour) ++j;
        ringOut[count++] = neighbour;
        if (j - i == 2 && integrals) {
          const Vec3d& n1 = faceNormals[sideTriangle(sides[i])];
          const Vec3d& n2 = faceNormals[sideTriangle(sides[i + 1])];
          if (dot(n1, n1) > 0 && dot(n2, n2) > 0)
            absMean += 0.25 * length(mesh.position(neighbour) - x) * angleBetweenUnit(n1, n2);
        } else if (j - i == 1) {
          boundary = true;  // (three or more triangles: a non-manifold edge, which adds nothing)
        }
        i = j;
      }
      mesh.ringStart[v + 1] = count;
      mesh.boundary[v] = boundary ? 1 : 0;
      mesh.vertexAreas[v] = area;
      mesh.vertexNormals[v] = normalizedOrZero(normal);
      if (integrals) {
        mesh.angleSums[v] = std::atan2(turnIm, turnRe) + 2 * M_PI * turns;
        mesh.integralAbsMean[v] = absMean;
        mesh.meanCurvatureNormals[v] = laplacian;
      }
    }
  });
  for (size_t v = 0; v < vertexCount; ++v) mesh.ringStart[v + 1] += mesh.ringStart[v];

  // Pass 2: the rings packed.
  mesh.ring.resize(mesh.ringStart[vertexCount]);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v < r.end(); ++v)
      std::copy_n(roomyRing.data() + 2 * size_t(mesh.cornerStart[v]), mesh.ringStart[v + 1] - mesh.ringStart[v],
                  mesh.ring.data() + mesh.ringStart[v]);
  });
  return mesh;
}

void gatherNeighbourhood(const CurvatureMesh& mesh, uint32_t v, int rings, NeighbourhoodScratch& scratch,
                         std::vector<uint32_t>& out) {
  out.clear();
  detail::LargeVector<uint32_t>& stamp = scratch.stamp;
  if (stamp.size() != mesh.vertexCount || scratch.generation == UINT32_MAX) {
    stamp.assign(mesh.vertexCount, 0);
    scratch.generation = 0;
  }
  const uint32_t mark = ++scratch.generation;
  stamp[v] = mark;
  for (const uint32_t* j = mesh.ringBegin(v); j != mesh.ringEnd(v); ++j) {
    stamp[*j] = mark;
    out.push_back(*j);
  }
  size_t begin = 0;
  for (int ring = 1; ring < rings; ++ring) {
    const size_t end = out.size();
    for (size_t i = begin; i < end; ++i) {
      const uint32_t u = out[i];
      for (const uint32_t* j = mesh.ringBegin(u); j != mesh.ringEnd(u); ++j)
        if (stamp[*j] != mark) {
          stamp[*j] = mark;
          out.push_back(*j);
        }
    }
    begin = end;
  }
}

}  // namespace geri::curvature_detail
