// Principal curvatures from a least-squares height function over each vertex's neighbourhood.
//
// In a frame whose third axis is the vertex normal, the neighbours' offsets (u, v, h) are fitted by
// h = a u² + b uv + c v² + d u + e v  (+ p u³ + q u²v + r uv² + s v³ where there are 12 or more
// neighbours), interpolating the vertex itself; where the fitted normal is tilted by more than
// about 6° from the frame's, the frame is rebuilt on it and the fit repeated once. Curvatures come
// from the fitted graph's first and second fundamental forms at the vertex, so a tilted frame
// (d, e ≠ 0) is accounted for rather than ignored.
// The cubic terms are what keep the estimate converging fast on irregular meshes: without them
// the neighbourhood's asymmetry aliases the surface's third-order terms into the second-order
// ones, an O(h) error, against O(h²) with them (Cazals & Pouget 2005, "Estimating differential
// quantities using polynomial fitting of osculating jets": a degree-n fit has k-th derivatives
// to O(h^(n−k+1))). One-ring estimators such as the cotangent Laplacian do not converge at all there.
#include "curvature/curvature_internal.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <utility>

namespace geri::curvature_detail {
namespace {

// Points beyond the vertex needed for each fit: the quadric's 5 unknowns, and for the cubic
// enough redundancy that the fit is not merely interpolating (a regular 2-ring has 18).
constexpr size_t kQuadricPoints = 5, kCubicPoints = 12;
// The slope |∇h| (tan of the tilt between the first frame and the fitted normal) above which to refit.
constexpr double kRefitSlope = 0.1;

// The moments Σ u^p v^q of the normal matrix, as (p, q) pairs by degree 2, 3, ..., maxDegree.
template <int maxDegree>
struct MomentTable {
  static constexpr int kCount = (maxDegree + 1) * (maxDegree + 2) / 2 - 3;
  int p[kCount] = {}, q[kCount] = {};
  constexpr MomentTable() {
    int k = 0;
    for (int degree = 2; degree <= maxDegree; ++degree)
      for (int i = 0; i <= degree; ++i, ++k) p[k] = i, q[k] = degree - i;
  }
};
template <int maxDegree>
inline constexpr MomentTable<maxDegree> kMomentTable{};

// One point's contributions to every moment and every right-hand side, written out in full (a
// loop over the tables kept each index a memory load: ~10 instructions per product, not 2).
template <int maxDegree, size_t... moment>
inline void addMoments(double* sum, const double* powerU, const double* powerV, std::index_sequence<moment...>) {
  ((sum[moment] += powerU[kMomentTable<maxDegree>.p[moment]] * powerV[kMomentTable<maxDegree>.q[moment]]), ...);
}
template <size_t... term>
inline void addHeightMoments(double* sum, double height, const double* powerU, const double* powerV,
                             std::index_sequence<term...>) {
  ((sum[term] += height * powerU[kHeightExponentU[term]] * powerV[kHeightExponentV[term]]), ...);
}

}  // namespace

template <int terms>
bool fitHeight(const CurvatureMesh& mesh, uint32_t vertex, const std::vector<uint32_t>& neighbours, const Vec3d& t1,
               const Vec3d& t2, const Vec3d& n, std::vector<double>& powers, double coefficients[terms]) {
  // The normal matrix of a monomial basis holds only moments Σ u^p v^q (entry (i, k) is the moment
  // of the product of terms i and k): 25 of degree 2 to 6 for the cubic rather than 45 distinct
  // products, and one moment Σ h u^p v^q per term for the right side. They are summed point by
  // point into independent accumulators (one per moment, each in point order), so the sums
  // overlap in the processor rather than waiting on one another.
  static_assert(terms == kQuadricTerms || terms == kCubicTerms || terms == kQuarticTerms);
  constexpr int maxDegree = terms == kQuarticTerms ? 8 : terms == kCubicTerms ? 6 : 4;
  constexpr int momentCount = MomentTable<maxDegree>::kCount;
  const size_t count = neighbours.size();
  powers.resize(3 * count);
  double* offsetU = powers.data();
  double* offsetV = offsetU + count;
  double* height = offsetV + count;
  const Vec3d x = mesh.position(vertex);
  double spreadU = 0, spreadV = 0;
  for (size_t j = 0; j < count; ++j) {
    const Vec3d d = mesh.position(neighbours[j]) - x;
    const double u = dot(d, t1), v = dot(d, t2), h = dot(d, n);
    offsetU[j] = u;
    offsetV[j] = v;
    height[j] = h;
    spreadU += u * u;
    spreadV += v * v;
  }
  if (!(spreadU > 0) || !(spreadV > 0)) return false;
  double momentSum[momentCount] = {}, heightSum[terms] = {};
  for (size_t j = 0; j < count; ++j) {
    double powerU[maxDegree + 1], powerV[maxDegree + 1];
    powerU[0] = powerV[0] = 1;
    powerU[1] = offsetU[j];
    powerV[1] = offsetV[j];
    for (int p = 2; p <= maxDegree; ++p) {
      powerU[p] = powerU[p - 1] * powerU[1];
      powerV[p] = powerV[p - 1] * powerV[1];
    }
    addMoments<maxDegree>(momentSum, powerU, powerV, std::make_index_sequence<momentCount>());
    addHeightMoments(heightSum, height[j], powerU, powerV, std::make_index_sequence<terms>());
  }
  // In units of the neighbourhood's RMS extent along each axis, ρ_u and ρ_v, the normal equations
  // are well scaled however stretched the neighbourhood: the moment Σ u^p v^q scales by
  // ρ_u^−p ρ_v^−q; heights are in units of ρ = √(ρ_u ρ_v).
  const double scaleU = std::sqrt(double(count) / spreadU), scaleV = std::sqrt(double(count) / spreadV);
  const double scaleH = std::sqrt(scaleU * scaleV);
  double powerOfScaleU[maxDegree + 1], powerOfScaleV[maxDegree + 1];
  powerOfScaleU[0] = powerOfScaleV[0] = 1;
  for (int k = 1; k <= maxDegree; ++k) {
    powerOfScaleU[k] = powerOfScaleU[k - 1] * scaleU;
    powerOfScaleV[k] = powerOfScaleV[k - 1] * scaleV;
  }
  double moment[maxDegree + 1][maxDegree + 1] = {};
  for (int k = 0; k < momentCount; ++k) {
    const int p = kMomentTable<maxDegree>.p[k], q = kMomentTable<maxDegree>.q[k];
    moment[p][q] = momentSum[k] * powerOfScaleU[p] * powerOfScaleV[q];
  }
  double m[terms * terms], rhs[terms];
  for (int i = 0; i < terms; ++i) {
    const int pu = kHeightExponentU[i], pv = kHeightExponentV[i];
    for (int k = 0; k < terms; ++k) m[i * terms + k] = moment[pu + kHeightExponentU[k]][pv + kHeightExponentV[k]];
    rhs[i] = heightSum[i] * powerOfScaleU[pu] * powerOfScaleV[pv] * scaleH;
  }
  if (!solveSymmetricPositive<terms>(m, rhs, 1e-10)) return false;
  // h/ρ = Σ c'·(u/ρ_u)^p (v/ρ_v)^q: the coefficient of u^p v^q is c'·ρ_u^−p ρ_v^−q·ρ.
  for (int i = 0; i < terms; ++i) {
    coefficients[i] = rhs[i] * powerOfScaleU[kHeightExponentU[i]] * powerOfScaleV[kHeightExponentV[i]] / scaleH;
    if (!std::isfinite(coefficients[i])) return false;
  }
  return true;
}

template bool fitHeight<kQuadricTerms>(const CurvatureMesh&, uint32_t, const std::vector<uint32_t>&, const Vec3d&,
                                       const Vec3d&, const Vec3d&, std::vector<double>&, double*);
template bool fitHeight<kCubicTerms>(const CurvatureMesh&, uint32_t, const std::vector<uint32_t>&, const Vec3d&,
                                     const Vec3d&, const Vec3d&, std::vector<double>&, double*);
template bool fitHeight<kQuarticTerms>(const CurvatureMesh&, uint32_t, const std::vector<uint32_t>&, const Vec3d&,
                                       const Vec3d&, const Vec3d&, std::vector<double>&, double*);

PrincipalField principalByFit(const CurvatureMesh& mesh, int rings, bool withNormals) {
  const size_t vertexCount = mesh.vertexCount;
  PrincipalField field;
  field.resize(vertexCount, withNormals);
  struct Scratch {
    NeighbourhoodScratch neighbourhood;
    std::vector<uint32_t> neighbours;
    std::vector<double> powers;
  };
  tbb::enumerable_thread_specific<Scratch> scratches;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, 512), [&](const tbb::blocked_range<size_t>& r) {
    Scratch& scratch = scratches.local();
    std::vector<uint32_t>& neighbours = scratch.neighbours;
    for (size_t vi = r.begin(); vi < r.end(); ++vi) {
      const uint32_t v = uint32_t(vi);
      field.k1[v] = field.k2[v] = 0;
      field.dir1[v] = field.dir2[v] = Vec3f();
      field.valid[v] = 0;
      if (withNormals) field.normal[v] = Vec3d();
      gatherNeighbourhood(mesh, v, rings, scratch.neighbourhood, neighbours);
      // Too few points for a quadric (a vertex of valence < 5): take one ring more.
      if (neighbours.size() < kQuadricPoints && rings < 2)
        gatherNeighbourhood(mesh, v, rings + 1, scratch.neighbourhood, neighbours);
      if (neighbours.size() < kQuadricPoints) continue;
      Vec3d n = mesh.vertexNormals[v];
      if (!(dot(n, n) > 0)) continue;
      const bool cubic = neighbours.size() >= kCubicPoints;
      double fit[kCubicTerms];  // u², uv, v², u, v, then the cubic terms
      Vec3d t1, t2;
      bool ok = true;
      for (int pass = 0; pass < 2 && ok; ++pass) {
        if (pass == 1) {
          // Refit in the frame of the fitted normal where the first frame was far off (the linear
          // terms absorb a small tilt: refitting below kRefitSlope changed no error we measured).
          if (fit[3] * fit[3] + fit[4] * fit[4] <= kRefitSlope * kRefitSlope) break;
          n = normalizedOrZero(n - t1 * fit[3] - t2 * fit[4]);
          if (!(dot(n, n) > 0)) ok = false;
        }
        t1 = anyPerpendicular(n);
        t2 = cross(n, t1);
        ok = ok && (cubic ? fitHeight<kCubicTerms>(mesh, v, neighbours, t1, t2, n, scratch.powers, fit)
                         : fitHeight<kQuadricTerms>(mesh, v, neighbours, t1, t2, n, scratch.powers, fit));
      }
      if (!ok) continue;
      // First fundamental form I = [[1 + d², de], [de, 1 + e²]] of the graph (u, v, h(u, v)) at 0,
      // second II = Hessian(h)/W with W = √(1 + d² + e²) for the normal (−d, −e, 1)/W. The shape
      // operator −I⁻¹·II (minus: positive where the surface bends away from n, as a sphere does
      // from its outward normal) is symmetric in the orthonormal basis I = LLᵀ gives: −L⁻¹·II·L⁻ᵀ.
      const double d = fit[3], e = fit[4], w = std::sqrt(1 + d * d + e * e);
      const double l11 = std::sqrt(1 + d * d), l21 = d * e / l11, l22 = std::sqrt(1 + e * e - l21 * l21);
      const double iiUU = 2 * fit[0] / w, iiUV = fit[1] / w, iiVV = 2 * fit[2] / w;
      // X = L⁻¹·II, then B = X·L⁻ᵀ.
      const double x11 = iiUU / l11, x12 = iiUV / l11;
      const double x21 = (iiUV - l21 * x11) / l22, x22 = (iiVV - l21 * x12) / l22;
      const double b11 = x11 / l11, b12 = (x12 - b11 * l21) / l22;
      const double b22 = (x22 - (x21 / l11) * l21) / l22;
      const SymmetricEigen2 eig = symmetricEigen2(-b11, -b12, -b22);
      // Eigenvector y in the orthonormal basis is x = L⁻ᵀ y in (u, v).
      const double xv = eig.v / l22, xu = (eig.u - l21 * xv) / l11;
      const Vec3d tangentU = t1 + n * d, tangentV = t2 + n * e;
      const Vec3d fittedNormal = normalizedOrZero(n - t1 * d - t2 * e);
      const Vec3d dir1 = normalizedOrZero(tangentU * xu + tangentV * xv);
      if (!(dot(dir1, dir1) > 0) || !std::isfinite(eig.k1) || !std::isfinite(eig.k2)) continue;
      field.k1[v] = eig.k1;
      field.k2[v] = eig.k2;
      field.dir1[v] = toVec3f(dir1);
      field.dir2[v] = toVec3f(cross(fittedNormal, dir1));
      if (withNormals) field.normal[v] = fittedNormal;
      field.valid[v] = 1;
    }
  });
  return field;
}

}  // namespace geri::curvature_detail
