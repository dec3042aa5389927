// Affine-invariant structures on elliptic parts of a triangle mesh by the co-normal construction
// of Vieira, Martinez, Andrade & Lewiner, "Estimating affine-invariant structures on triangle
// meshes" — used with the tensor method. It differences ν and then ξ over an edge, losing an
// order of h each time, so it converges on regular meshes only; the default is the quartic fit of
// curvature_affine_fit.cpp.
//
// The affine co-normal ν = K^(−1/4)·N comes from the principal estimator's Gaussian curvature
// and unit normal, N pointing into the surface's convex side (ν = −sign(H)·K^(−1/4)·n for the
// mesh's normal n), so that ξ points there too: inwards on an ovaloid, whichever way its
// triangles face. The Blaschke normal ξ solves ⟨ν_i, ξ_i⟩ = 1 exactly and ⟨D_j ν_i, ξ_i⟩ = 0 in the
// least-squares sense over the neighbourhood, D_j ν_i = (ν_j − ν_i)/‖x_j − x_i‖, weighted by the
// area of the triangles on edge ij (by the neighbour's Voronoi area for second-ring neighbours).
// The affine shape operator S_a w = −D_w ξ is then fitted per face and averaged per vertex as the
// Euclidean one is (Rusinkiewicz 2004), with ξ in place of n; it is not symmetric in general.
#include "curvature/curvature_internal.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>

namespace geri::curvature_detail {

AffineField affineByConormal(const CurvatureMesh& mesh, const PrincipalField& principal, int rings) {
  const size_t vertexCount = mesh.vertexCount;
  const uint32_t* triangles = mesh.triangles;

  // Co-normals where the surface is elliptic and the vertex interior.
  std::vector<Vec3d> conormal(vertexCount);
  std::vector<uint8_t> elliptic(vertexCount, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v < r.end(); ++v) {
      if (!principal.valid[v] || mesh.boundary[v]) continue;
      const double gaussian = principal.k1[v] * principal.k2[v], mean = principal.k1[v] + principal.k2[v];
      const Vec3d& n = principal.normal[v];
      if (!(gaussian > 0) || !(dot(n, n) > 0)) continue;
      conormal[v] = n * ((mean > 0 ? -1.0 : 1.0) / std::sqrt(std::sqrt(gaussian)));
      elliptic[v] = 1;
    }
  });

  AffineField field(vertexCount);

  // The Blaschke normal: ξ = ν/‖ν‖² + α a + β b with (a, b) spanning ν⊥ meets the hard constraint,
  // leaving a 2×2 least-squares problem for (α, β).
  std::vector<uint8_t> hasNormal(vertexCount, 0);
  struct Scratch {
    NeighbourhoodScratch neighbourhood;
    std::vector<uint32_t> neighbours;
    std::vector<double> edgeArea;
  };
  tbb::enumerable_thread_specific<Scratch> scratches;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, 512), [&](const tbb::blocked_range<size_t>& r) {
    Scratch& scratch = scratches.local();
    for (size_t vi = r.begin(); vi < r.end(); ++vi) {
      const uint32_t v = uint32_t(vi);
      if (!elliptic[v]) continue;
      gatherNeighbourhood(mesh, v, rings, scratch.neighbourhood, scratch.neighbours);
      // The first ringSize neighbours are the one-ring, in increasing order: sum the areas of the
      // triangles on each edge.
      const uint32_t ringSize = mesh.ringSize(v);
      scratch.edgeArea.assign(ringSize, 0.0);
      const auto ringBegin = scratch.neighbours.begin(), ringEnd = ringBegin + ringSize;
      for (uint32_t i = mesh.cornerStart[v]; i < mesh.cornerStart[v + 1]; ++i) {
        const uint32_t c = mesh.corners[i], t = c / 3, j = c % 3;
        const double area = mesh.triangle(t).area;
        for (uint32_t other : {triangles[3 * t + (j + 1) % 3], triangles[3 * t + (j + 2) % 3]}) {
          const auto at = std::lower_bound(ringBegin, ringEnd, other);
          if (at != ringEnd && *at == other) scratch.edgeArea[size_t(at - ringBegin)] += area;
        }
      }
      const Vec3d& nu = conormal[v];
      const double nu2 = dot(nu, nu);
      const Vec3d base = nu * (1 / nu2);
      const Vec3d a = anyPerpendicular(nu * (1 / std::sqrt(nu2)));
      const Vec3d b = normalizedOrZero(cross(nu, a));
      double m[4] = {0, 0, 0, 0}, rhs[2] = {0, 0};
      for (size_t k = 0; k < scratch.neighbours.size(); ++k) {
        const uint32_t j = scratch.neighbours[k];
        if (!elliptic[j]) continue;
        const double distance = length(mesh.position(j) - mesh.position(v));
        if (!(distance > 0)) continue;
        const Vec3d derivative = (conormal[j] - nu) * (1 / distance);
        const double w = k < ringSize ? scratch.edgeArea[k] : mesh.vertexAreas[j];
        const double da = dot(derivative, a), db = dot(derivative, b), d0 = dot(derivative, base);
        m[0] += w * da * da;
        m[1] += w * da * db;
        m[3] += w * db * db;
        rhs[0] -= w * d0 * da;
        rhs[1] -= w * d0 * db;
      }
      m[2] = m[1];
      if (!solveSymmetricPositive<2>(m, rhs, 1e-10)) continue;
      field.normal[v] = base + a * rhs[0] + b * rhs[1];
      hasNormal[v] = 1;
    }
  });

  // Per face: S_a from −Δξ along the edges, in the face's tangent frame (u along the edge opposite
  // corner 0), recomputed by each of the face's vertices rather than stored (see CurvatureMesh).
  auto faceOperator = [&](size_t t, const TriangleGeometry& geometry, Vec3d& u, Vec3d& v, double s[4]) {
    const uint32_t* idx = triangles + 3 * t;
    if (!hasNormal[idx[0]] || !hasNormal[idx[1]] || !hasNormal[idx[2]]) return false;
    const Vec3d p[3] = {mesh.position(idx[0]), mesh.position(idx[1]), mesh.position(idx[2])};
    u = normalizedOrZero(p[2] - p[1]);
    v = cross(geometry.normal, u);
    double edgeU[3], edgeV[3], changeU[3], changeV[3];
    for (int i = 0; i < 3; ++i) {
      const int a = (i + 1) % 3, b = (i + 2) % 3;
      const Vec3d edge = p[b] - p[a];
      const Vec3d change = field.normal[idx[a]] - field.normal[idx[b]];  // −Δξ
      edgeU[i] = dot(edge, u);
      edgeV[i] = dot(edge, v);
      changeU[i] = dot(change, u);
      changeV[i] = dot(change, v);
    }
    return fitFaceLinearMap(edgeU, edgeV, changeU, changeV, s);
  };

  // Per vertex: the faces' operators in the vertex frame, weighted by Voronoi area; defined only
  // where every incident face has one.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v < r.end(); ++v) {
      if (!hasNormal[v]) continue;
      const Vec3d& n = principal.normal[v];
      const Vec3d p1 = anyPerpendicular(n), p2 = cross(n, p1);
      double s[4] = {0, 0, 0, 0}, weights = 0;
      bool complete = true;
      for (uint32_t i = mesh.cornerStart[v]; i < mesh.cornerStart[v + 1] && complete; ++i) {
        const uint32_t corner = mesh.corners[i], t = corner / 3;
        const TriangleGeometry geometry = mesh.triangle(t);
        if (geometry.degenerate()) continue;
        Vec3d u, fv;
        double face[4];
        if (!faceOperator(t, geometry, u, fv, face)) {
          complete = false;
          break;
        }
        const double w = geometry.cornerArea[corner % 3];
        double rot[4];
        faceToVertexRotation(u, fv, geometry.normal, p1, p2, n, rot);
        // rot · S · rotᵀ
        const double t11 = rot[0] * face[0] + rot[1] * face[2], t12 = rot[0] * face[1] + rot[1] * face[3];
        const double t21 = rot[2] * face[0] + rot[3] * face[2], t22 = rot[2] * face[1] + rot[3] * face[3];
        s[0] += w * (t11 * rot[0] + t12 * rot[1]);
        s[1] += w * (t11 * rot[2] + t12 * rot[3]);
        s[2] += w * (t21 * rot[0] + t22 * rot[1]);
        s[3] += w * (t21 * rot[2] + t22 * rot[3]);
        weights += w;
      }
      if (!complete || !(weights > 0)) continue;
      for (double& x : s) x /= weights;
      const double mean = 0.5 * (s[0] + s[3]), gaussian = s[0] * s[3] - s[1] * s[2];
      // Real eigenvalues where S_a is self-adjoint for the Blaschke metric; a slightly negative
      // discriminant is discretisation noise near umbilics and reads as an umbilic.
      const double half = 0.5 * (s[0] - s[3]);
      const double discriminant = std::max(0.0, half * half + s[1] * s[2]);
      if (!std::isfinite(mean) || !std::isfinite(gaussian)) continue;
      field.mean[v] = mean;
      field.gaussian[v] = gaussian;
      field.k1[v] = mean + std::sqrt(discriminant);
      field.k2[v] = mean - std::sqrt(discriminant);
      field.valid[v] = 1;
    }
  });
  for (size_t v = 0; v < vertexCount; ++v)
    if (!field.valid[v]) field.normal[v] = Vec3d();
  return field;
}

}  // namespace geri::curvature_detail
