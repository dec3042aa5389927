// Principal curvatures from per-face shape operators averaged at the vertices:
// Rusinkiewicz 2004, "Estimating curvatures and their derivatives on triangle meshes".
#include "curvature/curvature_internal.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace geri::curvature_detail {

void faceToVertexRotation(const Vec3d& u, const Vec3d& v, const Vec3d& faceNormal, const Vec3d& p1, const Vec3d& p2,
                          const Vec3d& vertexNormal, double rotation[4]) {
  // Rodrigues with k = n_f × n_v (|k| = sin θ): R w = w cos θ + k × w + k (k·w) / (1 + cos θ).
  const double c = dot(faceNormal, vertexNormal);
  Vec3d ru = u, rv = v;
  if (c > -1 + 1e-12) {
    const Vec3d k = cross(faceNormal, vertexNormal);
    const double s = 1 / (1 + c);
    ru = u * c + cross(k, u) + k * (dot(k, u) * s);
    rv = v * c + cross(k, v) + k * (dot(k, v) * s);
  } else {
    ru = -u;  // opposite normals: no smallest rotation; a half turn about v's axis keeps v
    rv = v;
  }
  rotation[0] = dot(p1, ru);
  rotation[1] = dot(p1, rv);
  rotation[2] = dot(p2, ru);
  rotation[3] = dot(p2, rv);
}

namespace {

// Rusinkiewicz 2004, §3: triangle t's tensor (e, f, g) in its frame (u along the edge opposite
// corner 0, v = n × u), from its edges and the vertex normals' differences along them. Recomputed
// by each of the triangle's vertices rather than stored (see CurvatureMesh).
bool faceTensor(const CurvatureMesh& mesh, size_t t, const TriangleGeometry& geometry, Vec3d& u, Vec3d& v,
                double tensor[3]) {
  const uint32_t* idx = mesh.triangles + 3 * t;
  const Vec3d p[3] = {mesh.position(idx[0]), mesh.position(idx[1]), mesh.position(idx[2])};
  u = normalizedOrZero(p[2] - p[1]);
  v = cross(geometry.normal, u);
  double edgeU[3], edgeV[3], normalU[3], normalV[3];
  for (int i = 0; i < 3; ++i) {
    const int a = (i + 1) % 3, b = (i + 2) % 3;
    const Vec3d edge = p[b] - p[a];
    const Vec3d normalChange = mesh.vertexNormals[idx[b]] - mesh.vertexNormals[idx[a]];
    edgeU[i] = dot(edge, u);
    edgeV[i] = dot(edge, v);
    normalU[i] = dot(normalChange, u);
    normalV[i] = dot(normalChange, v);
  }
  return fitFaceShapeOperator(edgeU, edgeV, normalU, normalV, tensor[0], tensor[1], tensor[2]);
}

}  // namespace

PrincipalField principalByTensor(const CurvatureMesh& mesh, bool withNormals) {
  const size_t vertexCount = mesh.vertexCount;
  PrincipalField field;
  field.resize(vertexCount, false);
  if (withNormals) field.normal.assign(mesh.vertexNormals.begin(), mesh.vertexNormals.end());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v < r.end(); ++v) {
      field.k1[v] = field.k2[v] = 0;
      field.dir1[v] = field.dir2[v] = Vec3f();
      field.valid[v] = 0;
      const Vec3d& n = mesh.vertexNormals[v];
      if (!(dot(n, n) > 0)) continue;
      const Vec3d p1 = anyPerpendicular(n), p2 = cross(n, p1);
      // Rusinkiewicz 2004, §3.2: the faces' tensors in the vertex frame, weighted by the vertex's
      // share of each face's Voronoi area.
      double a = 0, b = 0, c = 0, weights = 0;
      for (uint32_t i = mesh.cornerStart[v]; i < mesh.cornerStart[v + 1]; ++i) {
        const uint32_t corner = mesh.corners[i], t = corner / 3;
        const TriangleGeometry geometry = mesh.triangle(t);
        const double w = geometry.cornerArea[corner % 3];
        Vec3d u, fv;
        double tensor[3];
        if (!(w > 0) || !faceTensor(mesh, t, geometry, u, fv, tensor)) continue;
        double rot[4];
        faceToVertexRotation(u, fv, geometry.normal, p1, p2, n, rot);
        // rot · [[e, f], [f, g]] · rotᵀ
        const double r1e = rot[0] * tensor[0] + rot[1] * tensor[1], r1f = rot[0] * tensor[1] + rot[1] * tensor[2];
        const double r2e = rot[2] * tensor[0] + rot[3] * tensor[1], r2f = rot[2] * tensor[1] + rot[3] * tensor[2];
        a += w * (r1e * rot[0] + r1f * rot[1]);
        b += w * (r1e * rot[2] + r1f * rot[3]);
        c += w * (r2e * rot[2] + r2f * rot[3]);
        weights += w;
      }
      if (!(weights > 0)) continue;
      const SymmetricEigen2 eig = symmetricEigen2(a / weights, b / weights, c / weights);
      if (!std::isfinite(eig.k1) || !std::isfinite(eig.k2)) continue;
      const Vec3d dir1 = p1 * eig.u + p2 * eig.v;
      field.k1[v] = eig.k1;
      field.k2[v] = eig.k2;
      field.dir1[v] = toVec3f(dir1);
      field.dir2[v] = toVec3f(cross(n, dir1));
      field.valid[v] = 1;
    }
  });
  return field;
}

}  // namespace geri::curvature_detail
