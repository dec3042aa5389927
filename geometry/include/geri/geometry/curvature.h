// Curvature of triangle meshes, per vertex: the discrete integral estimators (angle defect,
// dihedral and cotangent mean curvature), principal curvatures and directions, and the
// affine-invariant normal, shape operator and curvatures.
#pragma once

#include "geri/core/vec.h"
#include "geri/geometry/mesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace geri {

// The estimator behind k1, k2, dir1, dir2 (and the signed H and K reported with them).
enum class PrincipalCurvatureMethod {
  Tensor,  // Rusinkiewicz 2004, "Estimating curvatures and their derivatives on triangle meshes"
  Fit,     // least-squares fit over the neighbourhood (see curvature.cpp); the default
};

struct CurvatureOptions {
  bool discrete = true;    // gaussian, mean (cotangent), abs_mean (dihedral), abs_principal_sum
  bool principal = true;   // k1, k2, dir1, dir2
  bool affine = false;     // affine normal, shape operator and curvatures (needs K > 0)
  PrincipalCurvatureMethod method = PrincipalCurvatureMethod::Fit;
  int rings = 2;                // neighbourhood of the fitting estimator and the affine normal: 1 or 2
  int smoothingIterations = 0;  // rounds of area-weighted one-ring averaging of the scalar fields
};

// One entry per vertex in every vector that was computed (empty otherwise). Curvatures are in
// inverse model units (Gaussian ones squared); unit vectors are in model space.
struct CurvatureField {
  // Discrete estimators (Meyer, Desbrun, Schröder & Barr 2003; mixed Voronoi areas).
  std::vector<double> gaussianCurvature;   // (2π − Σα)/S inside, (π − Σα)/S on a boundary
  std::vector<double> meanCurvature;       // signed, from the cotangent Laplacian, + where convex
  std::vector<double> absMeanCurvature;    // (¼ Σ ‖e‖·|β|)/S: ∫|H| only where H keeps its sign
  std::vector<double> absPrincipalSum;     // |κ1| + |κ2| from the two above (Kim, Kim & Lee 2002)
  // Principal curvatures k1 ≥ k2 and their directions (tangent, unit, dir1 ⟂ dir2).
  std::vector<double> k1, k2;
  std::vector<Vec3f> dir1, dir2;
  // Affine-invariant structures (Vieira, Martinez, Andrade & Lewiner): the Blaschke normal ξ,
  // H_a = ½ tr S_a, K_a = det S_a and the affine principal curvatures.
  std::vector<Vec3f> affineNormal;
  std::vector<double> affineMeanCurvature, affineGaussianCurvature, affineK1, affineK2;
  // 1 where every computed field is defined at the vertex; 0 where some is not (for example the
  // affine ones where K ≤ 0, or isolated vertices). Undefined values are 0, never NaN.
  std::vector<uint8_t> valid;
  // ∫|κ1| + |κ2| and (∫ κ1² + κ2²)^½ over the mesh (the L1 and L2 norms of principal curvature).
  double principalL1 = 0, principalL2 = 0;
};

// Estimates curvature on a triangle mesh given by vertex positions and three indices per
// triangle. The mesh may have boundaries; non-manifold edges add nothing to the one-ring sums.
CurvatureField estimateCurvature(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& triangles,
                                 const CurvatureOptions& options = {});

// The attribute names annotateCurvature() stores (fixed: users, scene files and tools rely on
// them). Vectors have 3 components; curvature_valid is 1 or 0.
namespace curvature_names {
inline constexpr const char* kMean = "mean_curvature";          // (k1 + k2)/2 when k1, k2 are estimated
inline constexpr const char* kGaussian = "gaussian_curvature";  // k1·k2 when k1, k2 are estimated
inline constexpr const char* kDiscreteMean = "discrete_mean_curvature";          // cotangent H (with k1, k2)
inline constexpr const char* kDiscreteGaussian = "discrete_gaussian_curvature";  // angle-defect K (with k1, k2)
inline constexpr const char* kAbsMean = "abs_mean_curvature";
inline constexpr const char* kK1 = "k1";
inline constexpr const char* kK2 = "k2";
inline constexpr const char* kDir1 = "dir1";
inline constexpr const char* kDir2 = "dir2";
inline constexpr const char* kAffineNormal = "affine_normal";
inline constexpr const char* kAffineMean = "affine_mean_curvature";
inline constexpr const char* kAffineGaussian = "affine_gaussian_curvature";
inline constexpr const char* kAffineK1 = "affine_k1";
inline constexpr const char* kAffineK2 = "affine_k2";
inline constexpr const char* kValid = "curvature_valid";
}  // namespace curvature_names

// Estimates curvature on `mesh` (polygons are fanned into triangles for it) and stores every
// computed field as a vertex attribute under the names above, replacing attributes of the same
// name. Throws InputError naming `source` for a mesh without faces.
void annotateCurvature(PolygonMesh& mesh, const CurvatureOptions& options, const std::string& source);

// |κ1| + |κ2| at a vertex from its discrete integrals: the angle sum Σα of its corners (the
// integral Gaussian curvature is 2π − Σα inside, π − Σα on a boundary), the integral absolute
// mean curvature ¼ Σ ‖e‖·|β| over its edges and its area: 2|H| where K ≥ 0, else 2√(H² − K)
// (Kim, Kim & Lee 2002, DDEM). 0 for no area.
double absolutePrincipalCurvatureSum(double angleSum, bool boundary, double integralAbsMean, double vertexArea);

}  // namespace geri
