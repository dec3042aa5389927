// estimateCurvature: the discrete integral estimators of Meyer, Desbrun, Schröder & Barr (2003),
// "Discrete differential-geometry operators for triangulated 2-manifolds", here; the principal
// estimators in curvature_tensor.cpp and curvature_fit.cpp, the affine ones in
// curvature_affine.cpp, the shared adjacency in curvature_mesh.cpp.
#include "geri/geometry/curvature.h"

#include "curvature/curvature_internal.h"
#include "geri/core/error.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace geri {

double absolutePrincipalCurvatureSum(double angleSum, bool boundary, double integralAbsMean, double vertexArea) {
  if (!(vertexArea > 0)) return 0.0;
  const double gaussian = ((boundary ? M_PI : 2 * M_PI) - angleSum) / vertexArea;
  const double mean = integralAbsMean / vertexArea;
  return gaussian >= 0 ? 2 * mean : 2 * std::sqrt(mean * mean - gaussian);
}

namespace {

using namespace curvature_detail;

// Area-weighted averages over each vertex and its one-ring, among vertices where `valid` is set.
void smooth(const CurvatureMesh& mesh, const std::vector<uint8_t>& valid, int iterations,
            std::initializer_list<std::vector<double>*> fields) {
  std::vector<double> next;
  for (std::vector<double>* values : fields) {
    if (values->empty()) continue;
    for (int iteration = 0; iteration < iterations; ++iteration) {
      next = *values;
      tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.vertexCount, 4096), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t v = r.begin(); v < r.end(); ++v) {
          if (!valid[v]) continue;
          double sum = mesh.vertexAreas[v] * (*values)[v], weights = mesh.vertexAreas[v];
          for (const uint32_t* j = mesh.ringBegin(uint32_t(v)); j != mesh.ringEnd(uint32_t(v)); ++j)
            if (valid[*j]) {
              sum += mesh.vertexAreas[*j] * (*values)[*j];
              weights += mesh.vertexAreas[*j];
            }
          next[v] = weights > 0 ? sum / weights : (*values)[v];
        }
      });
      values->swap(next);
    }
  }
}

}  // namespace

CurvatureField estimateCurvature(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& triangles,
                                 const CurvatureOptions& options) {
  if (options.rings != 1 && options.rings != 2)
    throw InputError({"", 0, 0, "rings"}, "curvature: rings must be 1 or 2, not " + std::to_string(options.rings));
  if (options.smoothingIterations < 0 || options.smoothingIterations > 100)
    throw InputError({"", 0, 0, "smoothingIterations"},
                     "curvature: smoothingIterations must lie in 0..100, not " + std::to_string(options.smoothingIterations));
  const CurvatureMesh mesh = buildCurvatureMesh(positions, triangles, options.discrete);
  const size_t vertexCount = mesh.vertexCount;
  CurvatureField field;
  assignOnHugePages(field.valid, vertexCount, uint8_t(1));

  std::vector<uint8_t> hasArea;
  assignOnHugePages(hasArea, vertexCount, uint8_t(0));
  if (options.discrete) {
    assignOnHugePages(field.gaussianCurvature, vertexCount, 0.0);
    assignOnHugePages(field.meanCurvature, vertexCount, 0.0);
    assignOnHugePages(field.absMeanCurvature, vertexCount, 0.0);
    assignOnHugePages(field.absPrincipalSum, vertexCount, 0.0);
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, 2048), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v < r.end(); ++v) {
      hasArea[v] = mesh.vertexAreas[v] > 0 ? 1 : 0;
      if (!hasArea[v] || !options.discrete) continue;
      const double area = mesh.vertexAreas[v];
      const bool boundary = mesh.boundary[v] != 0;
      // The cotangent Laplacian Δx = (1/2S) Σ (cot α + cot β)(x_j − x_i) = −2H·n (Meyer et al. 2003, Eq. 8).
      const Vec3d laplacian = mesh.meanCurvatureNormals[v] * (1 / area);
      const double along = dot(laplacian, mesh.vertexNormals[v]);
      // Inside: ½‖Δx‖ signed by the normal. On a boundary Δx also has a large tangential part
      // (the missing triangles), so only its normal part −½⟨Δx, n⟩ is used.
      field.meanCurvature[v] = boundary ? -0.5 * along : (along > 0 ? -0.5 : 0.5) * length(laplacian);
      field.gaussianCurvature[v] = ((boundary ? M_PI : 2 * M_PI) - mesh.angleSums[v]) / area;
      field.absMeanCurvature[v] = mesh.integralAbsMean[v] / area;
      field.absPrincipalSum[v] =
          absolutePrincipalCurvatureSum(mesh.angleSums[v], boundary, mesh.integralAbsMean[v], area);
    }
  });
  if (options.discrete) {
    smooth(mesh, hasArea, options.smoothingIterations,
           {&field.gaussianCurvature, &field.meanCurvature, &field.absMeanCurvature, &field.absPrincipalSum});
    field.valid = hasArea;
  }

  PrincipalField principal;
  if (options.principal || options.affine) {
    principal = options.method == PrincipalCurvatureMethod::Tensor ? principalByTensor(mesh, options.affine)
                                                                   : principalByFit(mesh, options.rings, options.affine);
  }
  if (options.affine) {
    // From the unsmoothed principal curvatures: smoothing is for the reported fields only.
    AffineField affine = options.method == PrincipalCurvatureMethod::Tensor
                             ? affineByConormal(mesh, principal, options.rings)
                             : affineByFit(mesh, principal);
    smooth(mesh, affine.valid, options.smoothingIterations,
           {&affine.mean, &affine.gaussian, &affine.k1, &affine.k2});
    field.affineNormal.resize(vertexCount);
    for (size_t v = 0; v < vertexCount; ++v) field.affineNormal[v] = toVec3f(affine.normal[v]);
    field.affineMeanCurvature = std::move(affine.mean);
    field.affineGaussianCurvature = std::move(affine.gaussian);
    field.affineK1 = std::move(affine.k1);
    field.affineK2 = std::move(affine.k2);
    for (size_t v = 0; v < vertexCount; ++v) field.valid[v] &= affine.valid[v];
  }
  if (options.principal) {
    smooth(mesh, principal.valid, options.smoothingIterations, {&principal.k1, &principal.k2});
    field.k1 = std::move(principal.k1);
    field.k2 = std::move(principal.k2);
    field.dir1 = std::move(principal.dir1);
    field.dir2 = std::move(principal.dir2);
    for (size_t v = 0; v < vertexCount; ++v) field.valid[v] &= principal.valid[v];
  }

  // The norms over the vertices where their ingredients are defined, from the principal
  // curvatures if computed, else from the discrete |κ1| + |κ2| and κ1² + κ2² = 4H² − 2K.
  double l1 = 0, l2 = 0;
  for (size_t v = 0; v < vertexCount; ++v) {
    const double area = mesh.vertexAreas[v];
    if (options.principal) {
      if (!principal.valid[v]) continue;
      l1 += area * (std::abs(field.k1[v]) + std::abs(field.k2[v]));
      l2 += area * (field.k1[v] * field.k1[v] + field.k2[v] * field.k2[v]);
    } else if (options.discrete) {
      const double h = field.meanCurvature[v], k = field.gaussianCurvature[v];
      l1 += area * field.absPrincipalSum[v];
      l2 += area * std::max(0.0, 4 * h * h - 2 * k);
    }
  }
  field.principalL1 = l1;
  field.principalL2 = std::sqrt(l2);
  return field;
}

}  // namespace geri
