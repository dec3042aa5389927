// Affine-invariant structures from a local quartic height function — the default estimator
// (the co-normal construction of Vieira et al. is in curvature_affine.cpp).
//
// Affine curvature is a fourth-order quantity: ξ depends on third derivatives of the surface and
// S_a = −Dξ on fourth. Estimators that difference a per-vertex field twice over an edge (ν, then
// ξ) lose an order of h each time, which on irregular meshes leaves no convergence at all. Here
// each vertex fits h(u, v) = Σ c_pq u^p v^q, 1 ≤ p + q ≤ 4, over its three-ring in the frame of
// the principal estimator's normal, and evaluates the Blaschke structure of the graph
// x(u, v) = (u, v, h) at the origin in closed form. By Cazals & Pouget (2005) the fitted k-th
// derivatives carry an O(h^(5−k)) error, so ξ converges at O(h²) and S_a at O(h) on any
// triangulation.
//
// The graph's Blaschke structure (Nomizu & Sasaki 1994, "Affine Differential Geometry", §II.3;
// for n = 2): with F = Hess h positive definite, φ = det F, the Blaschke metric is
// G = φ^(−1/4)·F and ξ = ½ Δ_G x. Because the adjugate A = adj F of a Hessian is divergence-free,
// Δ_G u^k = −½ φ^(−7/4) (A ∇φ)^k, so
//   ξ^k = −¼ φ^(−7/4) (A ∇φ)^k  (k = u, v),   ξ^h = h_u ξ^u + h_v ξ^v + φ^(1/4),
// and D_l ξ = −x_*(S_a ∂_l) with x_* ∂_k = e_k + h_k e_h gives S_a's matrix in the basis
// (∂_u, ∂_v) as (S_a)^k_l = −∂_l ξ^k. Its trace/2, determinant and eigenvalues are H_a, K_a and
// the affine principal curvatures. Check: a sphere of radius r has F = I/r at the origin,
// h_uuuu = 3/r³, h_uuvv = 1/r³, giving ξ = r^(−1/2)·n and S_a = r^(−3/2)·I.
#include "curvature/curvature_internal.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>

namespace geri::curvature_detail {
namespace {

// Three rings: the quartic has 14 unknowns and a regular two-ring only 18 points, too few for a
// fit that averages rather than interpolates; a regular three-ring has 36.
constexpr int kAffineRings = 3;
constexpr size_t kQuarticPoints = 20;
// Fits per vertex: along the normal, then twice along the estimate of ξ (the second refit changes
// the result by far less than its error).
constexpr int kFramePasses = 5;
constexpr double kSettledChange = 0.1;

// Fourth derivatives from float positions: rounding δ ≈ 2^−24·|x| perturbs the fitted quartic
// coefficients by ~δ/ρ⁴ for a neighbourhood of radius ρ, against a fitting error of ~(κρ)², so a
// fixed number of rings stops converging and then diverges as the mesh is refined (from about 16k
// vertices on a unit sphere: H_a 0.75 % there, 9 % at 64k). Where the three-ring is smaller than
// the ρ that balances the two, κρ = (c·δκ)^(1/6) with κ = √K, the fit takes as many rings as reach
// it, up to kMaxAffineRings, and the error levels off near 1 % instead of rising. c is chosen on
// the sphere and ellipsoid tessellations of bench_curvature (--affine).
constexpr double kRoundingBalance = 5;
constexpr int kMaxAffineRings = 12;

int ringsAboveRoundingNoise(const CurvatureMesh& mesh, uint32_t v, const std::vector<uint32_t>& neighbours,
                            double curvature) {
  const Vec3d x = mesh.position(v);
  double radius2 = 0;
  for (uint32_t j : neighbours) {
    const Vec3d d = mesh.position(j) - x;
    radius2 += dot(d, d);
  }
  const double radius = std::sqrt(radius2 / double(neighbours.size()));
  const double rounding = std::ldexp(std::max({std::abs(x.x), std::abs(x.y), std::abs(x.z)}), -24);
  if (!(curvature > 0) || !(radius > 0) || !(rounding > 0)) return kAffineRings;
  const double wanted = std::pow(kRoundingBalance * rounding * curvature, 1.0 / 6.0) / curvature;
  if (!(wanted > radius)) return kAffineRings;
  return std::min(kMaxAffineRings, int(std::ceil(kAffineRings * wanted / radius)));
}

// A symmetric 2×2 matrix [[a, b], [b, c]].
struct Sym2 {
  double a = 0, b = 0, c = 0;
};
Sym2 adjugate(const Sym2& m) { return {m.c, -m.b, m.a}; }
double traceOfProduct(const Sym2& x, const Sym2& y) { return x.a * y.a + 2 * x.b * y.b + x.c * y.c; }
void multiply(const Sym2& m, double x, double y, double out[2]) {
  out[0] = m.a * x + m.b * y;
  out[1] = m.b * x + m.c * y;
}

struct AffineAtVertex {
  double normal[3];  // ξ in the fit's frame (u, v, h)
  double shape[4];   // S_a, row-major in the basis (∂_u, ∂_v)
};

// The Blaschke structure of the graph of h at the origin from its derivatives d[p][q] =
// ∂^(p+q) h / ∂u^p ∂v^q; false unless Hess h is positive definite.
bool blaschkeStructure(const double d[5][5], AffineAtVertex& out) {
  const Sym2 f{d[2][0], d[1][1], d[0][2]};
  const double phi = f.a * f.c - f.b * f.b;
  if (!(phi > 0) || !(f.a > 0)) return false;
  const Sym2 fu{d[3][0], d[2][1], d[1][2]}, fv{d[2][1], d[1][2], d[0][3]};
  const Sym2 fuu{d[4][0], d[3][1], d[2][2]}, fuv{d[3][1], d[2][2], d[1][3]}, fvv{d[2][2], d[1][3], d[0][4]};
  const Sym2 a = adjugate(f), au = adjugate(fu), av = adjugate(fv);
  // ∂_i φ = tr(A ∂_i F); ∂_il φ = tr(∂_l A ∂_i F) + tr(A ∂_il F).
  const double phiU = traceOfProduct(a, fu), phiV = traceOfProduct(a, fv);
  const double phiUU = traceOfProduct(au, fu) + traceOfProduct(a, fuu);
  const double phiUV = traceOfProduct(av, fu) + traceOfProduct(a, fuv);
  const double phiVV = traceOfProduct(av, fv) + traceOfProduct(a, fvv);
  // w = A∇φ and its derivatives ∂_l w = ∂_l A ∇φ + A ∂_l ∇φ.
  double w[2], wu[2], wv[2], t[2];
  multiply(a, phiU, phiV, w);
  multiply(au, phiU, phiV, wu);
  multiply(a, phiUU, phiUV, t);
  wu[0] += t[0];
  wu[1] += t[1];
  multiply(av, phiU, phiV, wv);
  multiply(a, phiUV, phiVV, t);
  wv[0] += t[0];
  wv[1] += t[1];
  const double g = std::pow(phi, -1.75);  // φ^(−7/4)
  out.normal[0] = -0.25 * g * w[0];
  out.normal[1] = -0.25 * g * w[1];
  out.normal[2] = d[1][0] * out.normal[0] + d[0][1] * out.normal[1] + std::sqrt(std::sqrt(phi));
  // (S_a)^k_l = −∂_l ξ^k = ¼ φ^(−7/4) (∂_l w^k − (7/4)(∂_l φ/φ) w^k).
  const double gradient[2] = {phiU / phi, phiV / phi};
  const double* dw[2] = {wu, wv};
  for (int k = 0; k < 2; ++k)
    for (int l = 0; l < 2; ++l) out.shape[2 * k + l] = 0.25 * g * (dw[l][k] - 1.75 * gradient[l] * w[k]);
  for (double x : out.normal)
    if (!std::isfinite(x)) return false;
  for (double x : out.shape)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

AffineField affineByFit(const CurvatureMesh& mesh, const PrincipalField& principal) {
  const size_t vertexCount = mesh.vertexCount;
  AffineField field(vertexCount);
  struct Scratch {
    NeighbourhoodScratch neighbourhood;
    std::vector<uint32_t> neighbours;
    std::vector<double> powers;
  };
  tbb::enumerable_thread_specific<Scratch> scratches;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, 256), [&](const tbb::blocked_range<size_t>& r) {
    Scratch& scratch = scratches.local();
    for (size_t vi = r.begin(); vi < r.end(); ++vi) {
      const uint32_t v = uint32_t(vi);
      if (!principal.valid[v] || mesh.boundary[v] || !(principal.k1[v] * principal.k2[v] > 0)) continue;
      Vec3d n = principal.normal[v];
      if (!(dot(n, n) > 0)) continue;
      gatherNeighbourhood(mesh, v, kAffineRings, scratch.neighbourhood, scratch.neighbours);
      if (scratch.neighbours.size() < kQuarticPoints) continue;
      {
        // Widen the neighbourhood where rounding of the positions would dominate the fit.
        const int rings = ringsAboveRoundingNoise(mesh, v, scratch.neighbours,
                                                  std::sqrt(principal.k1[v] * principal.k2[v]));
        if (rings > kAffineRings) gatherNeighbourhood(mesh, v, rings, scratch.neighbourhood, scratch.neighbours);
      }
      // Tangent axes along the principal axes of the neighbourhood's spread, so that the fit's
      // per-axis scaling conditions it on stretched neighbourhoods too.
      Vec3d t1 = anyPerpendicular(n), t2 = cross(n, t1);
      {
        double suu = 0, suv = 0, svv = 0;
        const Vec3d x = mesh.position(v);
        for (uint32_t j : scratch.neighbours) {
          const Vec3d d = mesh.position(j) - x;
          const double u = dot(d, t1), w = dot(d, t2);
          suu += u * u;
          suv += u * w;
          svv += w * w;
        }
        const SymmetricEigen2 axes = symmetricEigen2(suu, suv, svv);
        t1 = normalizedOrZero(t1 * axes.u + t2 * axes.v);
        t2 = cross(n, t1);
      }
      // Heights are measured along `along` (⟨along, n⟩ = 1, so the frame (t1, t2, along) has
      // determinant 1): first along n, then along the last estimate of ξ. At the fixed point the
      // frame is carried by an equi-affine map of the surface onto the mapped surface's, up to the
      // tangent plane's estimation error, so the neighbours' coordinates — and the fit and every
      // result — are the same: the estimate is affine-invariant by construction, not only in the
      // limit. Coordinates in that frame are read off the dual basis (t1*, t2*, n).
      Vec3d along = n;
      AffineAtVertex affine;
      bool ok = true;
      for (int pass = 0; pass < kFramePasses && ok; ++pass) {
        const Vec3d dual1 = t1 - n * dot(along, t1), dual2 = t2 - n * dot(along, t2);
        double c[kQuarticTerms];
        ok = fitHeight<kQuarticTerms>(mesh, v, scratch.neighbours, dual1, dual2, n, scratch.powers, c);
        if (!ok) break;
        // Face the frame's third axis to the convex side, once: h ↦ −h with v ↦ −v keeps the
        // frame right-handed and changes each coefficient by −(−1)^q.
        if (pass == 0 && c[0] + c[2] < 0) {
          for (int i = 0; i < kQuarticTerms; ++i)
            if (kHeightExponentV[i] % 2 == 0) c[i] = -c[i];
          t2 = t2 * -1.0;
          n = n * -1.0;
          along = n;
        }
        double d[5][5] = {};
        for (int i = 0; i < kQuarticTerms; ++i) {
          const int p = kHeightExponentU[i], q = kHeightExponentV[i];
          static constexpr double factorial[5] = {1, 1, 2, 6, 24};
          d[p][q] = factorial[p] * factorial[q] * c[i];
        }
        ok = blaschkeStructure(d, affine);
        if (!ok) break;
        const Vec3d xi = t1 * affine.normal[0] + t2 * affine.normal[1] + along * affine.normal[2];
        ok = dot(xi, n) > 0;
        if (!ok) break;
        // The frame iteration must have settled: a last step that still moves ξ by more than
        // kSettledChange means a neighbourhood too coarse or too noisy for a fourth-order fit
        // (seen on strongly stretched meshes), whose curvatures would be far off.
        if (pass == kFramePasses - 1)
          ok = length(xi - field.normal[v]) <= kSettledChange * length(xi);
        if (!ok) break;
        field.normal[v] = xi;
        // The next frame: the fitted tangent plane, spanned by x_u = t1 + h_u·along and
        // x_v = t2 + h_v·along, with heights along ξ.
        const Vec3d tangentU = t1 + along * c[3], tangentV = t2 + along * c[4];
        const Vec3d fittedNormal = normalizedOrZero(cross(tangentU, tangentV));
        const double normalPart = dot(xi, fittedNormal);
        ok = normalPart > 0;
        if (!ok) break;
        n = fittedNormal;
        t1 = normalizedOrZero(tangentU);
        t2 = cross(n, t1);
        along = xi * (1 / normalPart);
      }
      if (!ok) {
        field.normal[v] = Vec3d();
        continue;
      }
      const double* s = affine.shape;
      const double mean = 0.5 * (s[0] + s[3]), gaussian = s[0] * s[3] - s[1] * s[2];
      // Real eigenvalues where S_a is self-adjoint for the Blaschke metric, as for the smooth
      // surface; a slightly negative discriminant is fitting noise near umbilics.
      const double half = 0.5 * (s[0] - s[3]);
      const double root = std::sqrt(std::max(0.0, half * half + s[1] * s[2]));
      field.mean[v] = mean;
      field.gaussian[v] = gaussian;
      field.k1[v] = mean + root;
      field.k2[v] = mean - root;
      field.valid[v] = 1;
    }
  });
  return field;
}

}  // namespace geri::curvature_detail
