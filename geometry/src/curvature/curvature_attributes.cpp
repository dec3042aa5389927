// The `curvature` op: a CurvatureField stored on the mesh under the attribute names users and
// tools rely on (curvature.h).
#include "geri/geometry/curvature.h"

#include "geri/core/error.h"
#include "geri/geometry/mesh_ops.h"

#include <string>

namespace geri {

CurvatureSummary annotateCurvature(PolygonMesh& mesh, const CurvatureOptions& options, const std::string& source) {
  // Polygons are fanned for the estimate; the vertices (and so the attributes) are the mesh's own.
  std::vector<uint32_t> triangles;
  triangles.reserve(mesh.faceIndices.size());
  size_t corner = 0;
  for (uint32_t n : mesh.faceSizes) {
    for (uint32_t k = 1; k + 1 < n; ++k) {
      triangles.insert(triangles.end(), {mesh.faceIndices[corner], mesh.faceIndices[corner + k], mesh.faceIndices[corner + k + 1]});
    }
    corner += n;
  }
  if (triangles.empty()) throw InputError({source, 0, 0, ""}, "curvature needs a mesh with at least one face");
  requireModerateVertexDegree(mesh, "curvature", source);
  const CurvatureField field = estimateCurvature(mesh.positions, triangles, options);

  auto store = [&](VertexAttribute a) {  // replacing an attribute of the same name
    for (VertexAttribute& existing : mesh.vertexAttributes) {
      if (existing.name == a.name) {
        existing = std::move(a);
        return;
      }
    }
    mesh.vertexAttributes.push_back(std::move(a));
  };
  auto setScalar = [&](const char* name, const std::vector<double>& values) {
    if (!values.empty()) store({name, 1, std::vector<float>(values.begin(), values.end())});
  };
  auto setVector = [&](const char* name, const std::vector<Vec3f>& values) {
    if (values.empty()) return;
    VertexAttribute a{name, 3, {}};
    a.values.reserve(3 * values.size());
    for (const Vec3f& v : values) a.values.insert(a.values.end(), {v.x, v.y, v.z});
    store(std::move(a));
  };
  // mean_curvature and gaussian_curvature come from the principal curvatures where those were
  // estimated (the fit converges on irregular meshes, the one-ring formulas do not); the
  // one-ring values stay available under their own names.
  if (!field.k1.empty()) {
    std::vector<double> mean(field.k1.size()), gaussian(field.k1.size());
    for (size_t v = 0; v < mean.size(); ++v) {
      mean[v] = 0.5 * (field.k1[v] + field.k2[v]);
      gaussian[v] = field.k1[v] * field.k2[v];
    }
    setScalar(curvature_names::kMean, mean);
    setScalar(curvature_names::kGaussian, gaussian);
    setScalar(curvature_names::kDiscreteMean, field.meanCurvature);
    setScalar(curvature_names::kDiscreteGaussian, field.gaussianCurvature);
  } else {
    setScalar(curvature_names::kMean, field.meanCurvature);
    setScalar(curvature_names::kGaussian, field.gaussianCurvature);
  }
  setScalar(curvature_names::kAbsMean, field.absMeanCurvature);
  setScalar(curvature_names::kK1, field.k1);
  setScalar(curvature_names::kK2, field.k2);
  setVector(curvature_names::kDir1, field.dir1);
  setVector(curvature_names::kDir2, field.dir2);
  setVector(curvature_names::kAffineNormal, field.affineNormal);
  setScalar(curvature_names::kAffineMean, field.affineMeanCurvature);
  setScalar(curvature_names::kAffineGaussian, field.affineGaussianCurvature);
  setScalar(curvature_names::kAffineK1, field.affineK1);
  setScalar(curvature_names::kAffineK2, field.affineK2);
  setScalar(curvature_names::kValid, std::vector<double>(field.valid.begin(), field.valid.end()));
  CurvatureSummary summary;
  summary.principalL1 = field.principalL1;
  summary.principalL2 = field.principalL2;
  for (uint8_t v : field.valid) summary.invalidVertices += v == 0;
  return summary;
}

}  // namespace geri
