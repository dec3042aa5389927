// Curvature of triangle meshes, per vertex: the discrete integral estimators (angle defect,
// dihedral and cotangent mean curvature), principal curvatures and directions, and the
// affine-invariant normal, shape operator and curvatures.
#pragma once

#include "geri/core/vec.h"
#include "geri/geometry/mesh.h"
#include "geri/geometry/op_options.h"

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace geri {

// The estimator behind k1, k2, dir1, dir2. The signed meanCurvature and gaussianCurvature are the
// discrete ones whichever is chosen; the estimator's H and K are (k1 + k2)/2 and k1·k2.
enum class PrincipalCurvatureMethod {
  Tensor,  // Rusinkiewicz 2004, "Estimating curvatures and their derivatives on triangle meshes"
  // The default: a least-squares height function over `rings` rings in the frame of the vertex
  // normal (quadric plus cubic terms, where there are 12 or more neighbours), curvatures from the
  // fitted graph's fundamental forms. Keeps converging on irregular meshes, where one-ring
  // estimators stall (see curvature_fit.cpp).
  Fit,
};

// Signs: curvatures are positive where the surface bends away from the side its triangles face
// (counter-clockwise winding seen from that side), so a sphere of radius r with outward-facing
// triangles has H = k1 = k2 = +1/r and K = 1/r². S below is the vertex's mixed Voronoi area
// (Meyer, Desbrun, Schröder & Barr 2003, §3.3: Voronoi shares of non-obtuse triangles, halves and
// quarters of obtuse ones), which tiles the mesh exactly.
struct CurvatureOptions {
  bool discrete = true;    // gaussian, mean (cotangent), abs_mean (dihedral), abs_principal_sum
  bool principal = true;   // k1, k2, dir1, dir2
  bool affine = false;     // affine normal, shape operator and curvatures (needs K > 0)
  PrincipalCurvatureMethod method = PrincipalCurvatureMethod::Fit;
  // Neighbourhood of the principal fit and of the Tensor method's affine normal: 1 or 2 rings (a
  // vertex with fewer than 5 neighbours in one ring is fitted over two). The Fit method's affine
  // structures always use three rings or more.
  int rings = 2;
  // Rounds (0..100) of area-weighted averaging of each scalar field over the vertex and its one-ring
  // (among vertices where the field is defined). It removes noise but, on irregular meshes, adds an error
  // of the order of the edge length times the field's gradient.
  int smoothingIterations = 0;
};

// The options' one declaration (op_options.h); estimateCurvature() accepts exactly these ranges.
// `discrete` and `principal` are not scene keys (the op always computes both) but are keyed.
template <class Options, class Visit>
std::enable_if_t<std::is_same_v<std::remove_const_t<Options>, CurvatureOptions>> forEachOption(Options& o, Visit&& visit) {
  static const OpOption method =
      OpOption("method",
               "principal curvatures by a least-squares fit over the neighbourhood, or by the Rusinkiewicz (2004) "
               "curvature tensor; with `affine`, also how the affine structures are estimated (below)")
          .oneOf({{"fit", int(PrincipalCurvatureMethod::Fit)}, {"tensor", int(PrincipalCurvatureMethod::Tensor)}},
                 "curvature method");
  static const OpOption rings =
      OpOption("rings", "the principal fit's neighbourhood (and the co-normal construction's)").between(1, 2);
  static const OpOption affine =
      OpOption("affine", "also the affine-invariant normal and curvatures (defined where K > 0)");
  static const OpOption smoothing =
      OpOption("smoothing", "rounds of area-weighted one-ring averaging of the scalar fields").between(0, 100);
  static const OpOption discrete = OpOption("discrete", "the discrete estimators").notAKey();
  static const OpOption principal = OpOption("principal", "k1, k2, dir1, dir2").notAKey();
  visit(method, o.method);
  visit(rings, o.rings);
  visit(affine, o.affine);
  visit(smoothing, o.smoothingIterations);
  visit(discrete, o.discrete);
  visit(principal, o.principal);
}

// One entry per vertex in every vector that was computed (empty otherwise). Curvatures are in
// inverse model units (Gaussian ones squared); unit vectors are in model space.
struct CurvatureField {
  // Discrete estimators (Meyer, Desbrun, Schröder & Barr 2003; mixed Voronoi areas S).
  std::vector<double> gaussianCurvature;   // (2π − Σα)/S inside, (π − Σα)/S on a boundary
  // Signed, from the cotangent Laplacian Δx = −2H·n: ½‖Δx‖ with the sign of −⟨Δx, n⟩ for the
  // vertex normal n (on a boundary, where Δx also has a tangential part, −½⟨Δx, n⟩).
  std::vector<double> meanCurvature;
  // (¼ Σ ‖e‖·|β|)/S over the vertex's manifold edges, β the dihedral angle: |H| where the surface
  // is convex (K > 0); on saddles it measures something else (too large), so use it only there.
  std::vector<double> absMeanCurvature;
  std::vector<double> absPrincipalSum;     // |κ1| + |κ2| from the two above (Kim, Kim & Lee 2002)
  // Principal curvatures k1 ≥ k2 and their directions (tangent, unit, dir1 ⟂ dir2). Undefined
  // where the fit has fewer than 6 points (the vertex and 5 others) or the vertex no triangle.
  std::vector<double> k1, k2;
  std::vector<Vec3f> dir1, dir2;
  // Affine-invariant structures (Vieira, Martinez, Andrade & Lewiner, "Estimating affine-invariant
  // structures on triangle meshes"): the Blaschke normal ξ, H_a = ½ tr S_a, K_a = det S_a and the
  // affine principal curvatures affineK1 ≥ affineK2 (eigenvalues of the affine shape operator
  // S_a w = −D_w ξ, not symmetric in general; a negative discriminant, which only discretisation
  // noise near umbilics gives, reads as an umbilic). ξ points into the surface's convex side (into
  // a sphere or ellipsoid, whichever way the triangles face): on a sphere of radius r about c,
  // ξ = −r^(−3/2)·(x − c), H_a = r^(−3/2), K_a = r^(−3). With method Fit (the default), from a
  // quartic height function over three or more rings in an equi-affine frame along ξ (see
  // curvature_affine_fit.cpp); with Tensor, from the co-normal ν = K^(−1/4)·N of the tensor's K by
  // the least squares of Vieira et al. (curvature_affine.cpp). Undefined (0, and valid = 0) where
  // K ≤ 0, on boundary vertices, and where the estimate is unstable (Fit: the fitted Hessian is not
  // definite or the frame does not settle; Tensor: a neighbour lacks ξ).
  std::vector<Vec3f> affineNormal;
  std::vector<double> affineMeanCurvature, affineGaussianCurvature, affineK1, affineK2;
  // 1 where every computed field is defined at the vertex; 0 where some is not (for example the
  // affine ones where K ≤ 0, or isolated vertices). Undefined values are 0, never NaN.
  std::vector<uint8_t> valid;
  // ∫|κ1| + |κ2| and (∫ κ1² + κ2²)^½ over the mesh (the L1 and L2 norms of principal curvature),
  // as Σ S·(...) over the vertices where defined: from k1, k2 if computed, else from the discrete
  // fields (absPrincipalSum and 4H² − 2K).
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

// What annotateCurvature() found, for its report: the L1 and L2 norms of principal curvature
// over the mesh and how many vertices have a field undefined (curvature_valid 0).
struct CurvatureSummary {
  double principalL1 = 0, principalL2 = 0;
  size_t invalidVertices = 0;
};

// Estimates curvature on `mesh` (polygons are fanned into triangles for it) and stores every
// computed field as a vertex attribute under the names above, replacing attributes of the same
// name. Throws InputError naming `source` for a mesh without faces.
CurvatureSummary annotateCurvature(PolygonMesh& mesh, const CurvatureOptions& options, const std::string& source);

// One triangle of a vertex's fan: its vertex ids and their positions.
struct CurvatureFanTriangle {
  uint32_t vertex[3];
  double position[3][3];
};

// |κ1| + |κ2| at `center` from the triangles around it alone (any order), by the same discrete
// integrals and mixed Voronoi area as estimateCurvature()'s absPrincipalSum: for callers that
// evaluate neighbourhoods that do not exist yet (simplification's candidate collapses). *area,
// if given, receives the vertex's mixed Voronoi area.
double fanAbsolutePrincipalCurvatureSum(uint32_t center, const CurvatureFanTriangle* fan, size_t count,
                                        double* area = nullptr);

// |κ1| + |κ2| at a vertex from its discrete integrals: the angle sum Σα of its corners (the
// integral Gaussian curvature is 2π − Σα inside, π − Σα on a boundary), the integral absolute
// mean curvature ¼ Σ ‖e‖·|β| over its edges and its area: 2|H| where K ≥ 0, else 2√(H² − K)
// (Kim, Kim & Lee 2002, DDEM). 0 for no area.
double absolutePrincipalCurvatureSum(double angleSum, bool boundary, double integralAbsMean, double vertexArea);

}  // namespace geri
