// estimateCurvature() against closed forms on analytic surfaces tessellated here
// (curvature_test_surfaces.h: sphere, torus R = 1 r = 0.4, ellipsoid (1, 0.7, 0.4), paraboloid
// z = (x² + y²)/2), regular, jittered and irregular (jitter + Delaunay flips), plus its parts
// alone: the LDLᵀ solver and the per-face least squares on hand-computed systems.
//
// Errors are means over the measured vertices of |est − exact| / max(|exact|, 0.1). Bounds are
// the values measured on these fixtures (fixed seeds) with a margin of about 1.5×, so a change
// that costs accuracy fails here; the convergence checks ask for a fall of at least a factor 2.5
// per 4× vertices where the estimator is second order (O(h²) would give 4×).
#include "geri/core/error.h"
#include "geri/geometry/curvature.h"

#include "curvature/curvature_internal.h"
#include "geometry/fixtures/curvature_test_surfaces.h"

#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <tuple>
#include <vector>

namespace {

using geri::CurvatureField;
using geri::CurvatureOptions;
using geri::estimateCurvature;
using geri::PrincipalCurvatureMethod;
using geri::Vec3f;
using namespace geri::curvature_test;
using geri::curvature_detail::Vec3d;

// The fixtures, made once per process: the irregular ones' edge flips are the slow part.
const SurfaceMesh& fixture(Surface s, Layout layout, int vertices) {
  static std::map<std::tuple<int, int, int>, SurfaceMesh> cache;
  const auto key = std::make_tuple(int(s), int(layout), vertices);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, makeSurfaceMesh(s, layout, vertices)).first;
  return it->second;
}

CurvatureOptions discreteOnly() {
  CurvatureOptions o;
  o.principal = false;
  return o;
}
CurvatureOptions principalOnly(PrincipalCurvatureMethod method, int rings = 2) {
  CurvatureOptions o;
  o.discrete = false;
  o.method = method;
  o.rings = rings;
  return o;
}

struct Errors {
  double mean = 0, gaussian = 0;
};

// H and K from the principal curvatures if the field has them, else the discrete ones.
Errors errorsOf(const SurfaceMesh& mesh, const CurvatureField& field) {
  Errors e;
  size_t n = 0;
  const bool principal = !field.k1.empty();
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    if (!mesh.measured[v] || !field.valid[v]) continue;
    const ExactCurvature exact = exactAt(mesh, v);
    e.mean += relativeError(principal ? 0.5 * (field.k1[v] + field.k2[v]) : field.meanCurvature[v], exact.mean());
    e.gaussian += relativeError(principal ? field.k1[v] * field.k2[v] : field.gaussianCurvature[v], exact.gaussian());
    ++n;
  }
  REQUIRE(n > 0);
  e.mean /= double(n);
  e.gaussian /= double(n);
  return e;
}

Errors errorsOf(Surface s, Layout layout, int vertices, const CurvatureOptions& options) {
  const SurfaceMesh& mesh = fixture(s, layout, vertices);
  return errorsOf(mesh, estimateCurvature(mesh.positions, mesh.triangles, options));
}

bool allFinite(const CurvatureField& f) {
  auto finite = [](const std::vector<double>& values) {
    return std::all_of(values.begin(), values.end(), [](double x) { return std::isfinite(x); });
  };
  auto finiteVectors = [](const std::vector<Vec3f>& values) {
    return std::all_of(values.begin(), values.end(), [](const Vec3f& x) { return geri::isFinite(x); });
  };
  return finite(f.gaussianCurvature) && finite(f.meanCurvature) && finite(f.absMeanCurvature) &&
         finite(f.absPrincipalSum) && finite(f.k1) && finite(f.k2) && finiteVectors(f.dir1) &&
         finiteVectors(f.dir2) && finiteVectors(f.affineNormal) && finite(f.affineMeanCurvature) &&
         finite(f.affineGaussianCurvature) && finite(f.affineK1) && finite(f.affineK2) &&
         std::isfinite(f.principalL1) && std::isfinite(f.principalL2);
}

// The resolutions of the convergence checks.
constexpr int kSizes[3] = {1000, 4000, 16000};
constexpr Surface kSurfaces[4] = {Surface::Sphere, Surface::Torus, Surface::Ellipsoid, Surface::Paraboloid};

// Each level's error at most `factor` times the previous one's, or below `floor` (float rounding
// of the positions: an exact estimator's error then grows as the edges shrink).
void checkFalls(const char* what, const double (&errors)[3], double factor, double floor = 0) {
  for (int i = 1; i < 3; ++i) {
    INFO(what << ": " << errors[0] << " → " << errors[1] << " → " << errors[2]);
    CHECK((errors[i] <= factor * errors[i - 1] || errors[i] < floor));
  }
}

}  // namespace

TEST_SUITE("curvature") {
  TEST_CASE("the LDLᵀ solver alone, on a system factored by hand") {
    // A = L·D·Lᵀ with L = [[1, 0, 0], [½, 1, 0], [½, ½, 1]] and D = diag(4, 4, 4):
    // d2 = 5 − ½·½·4 = 4, l32 = (3 − ½·½·4)/4 = ½, d3 = 6 − ¼·4 − ¼·4 = 4. x = (1, −1, 2).
    double a[9] = {4, 2, 2, 2, 5, 3, 2, 3, 6};
    double b[3] = {6, 3, 11};
    REQUIRE(geri::curvature_detail::solveSymmetricPositive<3>(a, b));
    CHECK(a[4] == doctest::Approx(4));  // d2, which needs l21 set before it is read
    CHECK(a[7] == doctest::Approx(0.5));
    CHECK(a[8] == doctest::Approx(4));
    CHECK(b[0] == doctest::Approx(1));
    CHECK(b[1] == doctest::Approx(-1));
    CHECK(b[2] == doctest::Approx(2));
    // Singular and indefinite matrices are refused, not solved.
    double singular[4] = {1, 1, 1, 1}, rhs[2] = {1, 1};
    CHECK_FALSE(geri::curvature_detail::solveSymmetricPositive<2>(singular, rhs));
    double indefinite[4] = {1, 2, 2, 1}, rhs2[2] = {1, 1};
    CHECK_FALSE(geri::curvature_detail::solveSymmetricPositive<2>(indefinite, rhs2));
  }

  TEST_CASE("the per-face tensor fit alone: an exact case and a least-squares case by hand") {
    // Edges (1, 0), (−1, 1), (0, −1) of a right triangle in its own frame.
    const double eu[3] = {1, -1, 0}, ev[3] = {0, 1, -1};
    double e = 0, f = 0, g = 0;
    // Normal differences II·edge for II = [[2, ½], [½, 1]]: recovered exactly.
    const double nu[3] = {2, -1.5, -0.5}, nv[3] = {0.5, 0.5, -1};
    REQUIRE(geri::curvature_detail::fitFaceShapeOperator(eu, ev, nu, nv, e, f, g));
    CHECK(e == doctest::Approx(2));
    CHECK(f == doctest::Approx(0.5));
    CHECK(g == doctest::Approx(1));
    // Only the first edge's normal changes, by (1, 0): the normal equations are
    // [[2, −1, 0], [−1, 4, −1], [0, −1, 2]]·(e, f, g) = (1, 0, 0), so (e, f, g) = (7, 2, 1)/12.
    const double mu[3] = {1, 0, 0}, mv[3] = {0, 0, 0};
    REQUIRE(geri::curvature_detail::fitFaceShapeOperator(eu, ev, mu, mv, e, f, g));
    CHECK(e == doctest::Approx(7.0 / 12));
    CHECK(f == doctest::Approx(2.0 / 12));
    CHECK(g == doctest::Approx(1.0 / 12));
    // The unsymmetric fit recovers a general linear map exactly: S = [[1, 2], [−1, 3]].
    const double su[3] = {1, 1, -2}, sv[3] = {-1, 4, -3};
    double s[4];
    REQUIRE(geri::curvature_detail::fitFaceLinearMap(eu, ev, su, sv, s));
    CHECK(s[0] == doctest::Approx(1));
    CHECK(s[1] == doctest::Approx(2));
    CHECK(s[2] == doctest::Approx(-1));
    CHECK(s[3] == doctest::Approx(3));
    // A degenerate face (all edges parallel) is refused.
    const double du[3] = {1, -2, 1}, dv[3] = {0, 0, 0};
    CHECK_FALSE(geri::curvature_detail::fitFaceShapeOperator(du, dv, nu, nv, e, f, g));
  }

  TEST_CASE("symmetric 2×2 eigen-decomposition") {
    const auto eig = geri::curvature_detail::symmetricEigen2(2, 1, 2);
    CHECK(eig.k1 == doctest::Approx(3));
    CHECK(eig.k2 == doctest::Approx(1));
    CHECK(std::abs(eig.u) == doctest::Approx(std::sqrt(0.5)));
    CHECK(eig.u * eig.v > 0);
    const auto diagonal = geri::curvature_detail::symmetricEigen2(-1, 0, 5);
    CHECK(diagonal.k1 == doctest::Approx(5));
    CHECK(diagonal.k2 == doctest::Approx(-1));
    CHECK(std::abs(diagonal.v) == doctest::Approx(1));
  }

  TEST_CASE("K·S sums to 2π·χ with S the mixed Voronoi area (discrete Gauss–Bonnet)") {
    // Σ (2π − Σα) = 2πχ exactly, whatever the triangles: 4π on the sphere, 0 on the torus. With
    // S_i recomputed here from Meyer et al. (2003) — ⅛ Σ (|PR|² cot Q + |PQ|² cot R) in
    // non-obtuse triangles, area/2 at an obtuse corner and area/4 at the others — the reported
    // K_i·S_i must add up to it, and the S_i to the mesh's area.
    for (Surface s : {Surface::Sphere, Surface::Torus, Surface::Ellipsoid}) {
      CAPTURE(surfaceName(s));
      const SurfaceMesh& mesh = fixture(s, Layout::Irregular, 4000);
      const CurvatureField f = estimateCurvature(mesh.positions, mesh.triangles, discreteOnly());
      std::vector<double> area(mesh.positions.size(), 0.0);
      double total = 0;
      for (size_t t = 0; t < mesh.triangles.size(); t += 3) {
        Vec3d p[3];
        for (int j = 0; j < 3; ++j) p[j] = Vec3d(mesh.positions[mesh.triangles[t + j]]);
        const double twice = length(cross(p[1] - p[0], p[2] - p[0]));
        total += twice / 2;
        double cot[3], edge2[3];
        bool obtuse = false;
        for (int j = 0; j < 3; ++j) {
          const Vec3d a = p[(j + 1) % 3] - p[j], b = p[(j + 2) % 3] - p[j];
          cot[j] = dot(a, b) / twice;
          edge2[j] = dot(p[(j + 2) % 3] - p[(j + 1) % 3], p[(j + 2) % 3] - p[(j + 1) % 3]);  // opposite corner j
          obtuse = obtuse || cot[j] < 0;
        }
        for (int j = 0; j < 3; ++j) {
          const int q = (j + 1) % 3, r = (j + 2) % 3;
          area[mesh.triangles[t + j]] += obtuse ? (cot[j] < 0 ? twice / 4 : twice / 8)
                                                : (edge2[q] * cot[q] + edge2[r] * cot[r]) / 8;
        }
      }
      double integral = 0, areas = 0;
      for (size_t v = 0; v < mesh.positions.size(); ++v) {
        integral += f.gaussianCurvature[v] * area[v];
        areas += area[v];
      }
      CHECK(integral == doctest::Approx(s == Surface::Torus ? 0.0 : 4 * M_PI).epsilon(1e-9).scale(1));
      CHECK(areas == doctest::Approx(total).epsilon(1e-12));
    }
  }

  TEST_CASE("sign convention: positive where the surface bends away from its normal") {
    // Sphere of radius 2 with outward triangles: H = k1 = k2 = +½; inward triangles flip them all.
    SurfaceMesh mesh = fixture(Surface::Sphere, Layout::Jittered, 4000);
    for (Vec3f& p : mesh.positions) p = p * 2.0f;
    SurfaceMesh inward = mesh;
    for (size_t t = 0; t < inward.triangles.size(); t += 3) std::swap(inward.triangles[t + 1], inward.triangles[t + 2]);
    for (PrincipalCurvatureMethod method : {PrincipalCurvatureMethod::Fit, PrincipalCurvatureMethod::Tensor}) {
      CurvatureOptions o;
      o.method = method;
      const CurvatureField out = estimateCurvature(mesh.positions, mesh.triangles, o);
      const CurvatureField in = estimateCurvature(inward.positions, inward.triangles, o);
      for (size_t v = 0; v < mesh.positions.size(); v += 97) {
        CHECK(out.meanCurvature[v] == doctest::Approx(0.5).epsilon(0.05));
        CHECK(out.gaussianCurvature[v] == doctest::Approx(0.25).epsilon(0.05));
        CHECK(out.k1[v] == doctest::Approx(0.5).epsilon(0.01));
        CHECK(out.k2[v] == doctest::Approx(0.5).epsilon(0.01));
        CHECK(in.meanCurvature[v] == doctest::Approx(-0.5).epsilon(0.05));
        CHECK(in.gaussianCurvature[v] == doctest::Approx(0.25).epsilon(0.05));
        CHECK(in.k1[v] == doctest::Approx(-0.5).epsilon(0.01));
        CHECK(in.k2[v] == doctest::Approx(-0.5).epsilon(0.01));
        CHECK(out.k1[v] >= out.k2[v]);
        CHECK(in.k1[v] >= in.k2[v]);
      }
    }
    // The paraboloid faces +z, towards which it bends: k1 = −(1 + ρ²)^(−3/2) ≥ k2 = −(1 + ρ²)^(−1/2).
    const SurfaceMesh& bowl = fixture(Surface::Paraboloid, Layout::Regular, 4000);
    const CurvatureField f = estimateCurvature(bowl.positions, bowl.triangles);
    for (size_t v = 0; v < bowl.positions.size(); ++v) {
      if (!bowl.measured[v]) continue;
      const ExactCurvature exact = exactAt(bowl, v);
      CHECK(f.k1[v] == doctest::Approx(exact.k1).epsilon(0.01));
      CHECK(f.k2[v] == doctest::Approx(exact.k2).epsilon(0.01));
      CHECK(f.meanCurvature[v] < 0);
    }
  }

  TEST_CASE("regular meshes: every estimator converges") {
    for (Surface s : kSurfaces) {
      CAPTURE(surfaceName(s));
      double oneRingH[3], oneRingK[3], tensorH[3], tensorK[3], fitH[3], fitK[3];
      for (int i = 0; i < 3; ++i) {
        const Errors oneRing = errorsOf(s, Layout::Regular, kSizes[i], discreteOnly());
        const Errors tensor = errorsOf(s, Layout::Regular, kSizes[i], principalOnly(PrincipalCurvatureMethod::Tensor));
        const Errors fit = errorsOf(s, Layout::Regular, kSizes[i], principalOnly(PrincipalCurvatureMethod::Fit));
        oneRingH[i] = oneRing.mean, oneRingK[i] = oneRing.gaussian;
        tensorH[i] = tensor.mean, tensorK[i] = tensor.gaussian;
        fitH[i] = fit.mean, fitK[i] = fit.gaussian;
      }
      // On the sphere the cotangent H and the tensor (with Max's normals) are exact but for the
      // float rounding of the positions, which is what the 1e-4 floor admits.
      checkFalls("one-ring H", oneRingH, 0.6, 1e-4);
      checkFalls("one-ring K", oneRingK, 0.7, 1e-4);
      checkFalls("tensor H", tensorH, 0.6, 1e-4);
      checkFalls("tensor K", tensorK, 0.6, 1e-4);
      checkFalls("fit H", fitH, 0.4);
      checkFalls("fit K", fitK, 0.4);
      CHECK(oneRingH[2] < 1e-3);
      CHECK(oneRingK[2] < 1e-3);
      CHECK(tensorH[2] < 3e-3);
      CHECK(tensorK[2] < 5e-3);
      CHECK(fitH[2] < 1e-2);
      CHECK(fitK[2] < 1.1e-2);
    }
  }

  TEST_CASE("irregular meshes: the fit keeps converging where one-ring estimators stall") {
    for (Surface s : kSurfaces) {
      CAPTURE(surfaceName(s));
      double fitH[3], fitK[3];
      for (int i = 0; i < 3; ++i) {
        const Errors fit = errorsOf(s, Layout::Irregular, kSizes[i], principalOnly(PrincipalCurvatureMethod::Fit));
        fitH[i] = fit.mean;
        fitK[i] = fit.gaussian;
      }
      checkFalls("fit H", fitH, 0.4);
      checkFalls("fit K", fitK, 0.4);
      CHECK(fitH[2] < 1e-2);
      CHECK(fitK[2] < 1.5e-2);
      // The one-ring estimators (and the tensor, on all but the sphere) do not fall with
      // resolution here: at the finest level they are well behind.
      const Errors oneRing = errorsOf(s, Layout::Irregular, kSizes[2], discreteOnly());
      CHECK(oneRing.mean > 5 * fitH[2]);
      CHECK(oneRing.gaussian > 5 * fitK[2]);
    }
  }

  TEST_CASE("rings: two rings beat one on irregular meshes, and a short ring grows") {
    for (Surface s : {Surface::Torus, Surface::Ellipsoid, Surface::Paraboloid}) {
      CAPTURE(surfaceName(s));
      const Errors one = errorsOf(s, Layout::Irregular, 16000, principalOnly(PrincipalCurvatureMethod::Fit, 1));
      const Errors two = errorsOf(s, Layout::Irregular, 16000, principalOnly(PrincipalCurvatureMethod::Fit, 2));
      CHECK(two.gaussian < one.gaussian);
      CHECK(one.gaussian < 5e-2);
    }
    // A vertex of valence 4 has too few neighbours for a quadric in its one-ring; its two-ring is used.
    std::vector<Vec3f> positions;
    std::vector<uint32_t> triangles;
    const int side = 5;
    for (int i = 0; i < side; ++i)
      for (int j = 0; j < side; ++j) {
        const float x = float(j - 2) * 0.1f, y = float(i - 2) * 0.1f;
        positions.push_back({x, y, 0.5f * (x * x + y * y)});
      }
    for (int i = 0; i + 1 < side; ++i)
      for (int j = 0; j + 1 < side; ++j) {
        const uint32_t a = uint32_t(i * side + j), b = a + 1, c = a + side, d = c + 1;
        // Diagonals alternate, none of them at the centre, which so has valence 4.
        if ((i + j) % 2 == 0) triangles.insert(triangles.end(), {a, b, c, b, d, c});
        else triangles.insert(triangles.end(), {a, b, d, a, d, c});
      }
    CurvatureOptions o;
    o.rings = 1;
    const CurvatureField f = estimateCurvature(positions, triangles, o);
    const size_t centre = 2 * side + 2;
    CHECK(f.valid[centre] == 1);
    CHECK(f.k1[centre] == doctest::Approx(-1).epsilon(0.02));
    CHECK(f.k2[centre] == doctest::Approx(-1).epsilon(0.02));
  }

  TEST_CASE("a UV sphere: poles of valence 200 among slivers") {
    // Latitude–longitude sphere of radius 1: 200 segments, 60 rings, two pole vertices.
    const int segments = 200, rings = 60;
    std::vector<Vec3f> positions = {{0, 0, 1}, {0, 0, -1}};
    for (int i = 1; i < rings; ++i)
      for (int j = 0; j < segments; ++j) {
        const double theta = M_PI * i / rings, phi = 2 * M_PI * j / segments;
        positions.push_back(geri::curvature_detail::toVec3f(
            Vec3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta))));
      }
    auto at = [&](int i, int j) { return uint32_t(2 + (i - 1) * segments + (j % segments)); };
    std::vector<uint32_t> triangles;
    for (int j = 0; j < segments; ++j) {
      triangles.insert(triangles.end(), {0, at(1, j), at(1, j + 1)});
      triangles.insert(triangles.end(), {1, at(rings - 1, j + 1), at(rings - 1, j)});
      for (int i = 1; i + 1 < rings; ++i)
        triangles.insert(triangles.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
    CurvatureOptions o;
    o.affine = true;
    for (PrincipalCurvatureMethod method : {PrincipalCurvatureMethod::Fit, PrincipalCurvatureMethod::Tensor}) {
      o.method = method;
      CAPTURE(int(method));
      const CurvatureField f = estimateCurvature(positions, triangles, o);
      CHECK(allFinite(f));
      for (uint32_t pole : {0u, 1u}) {
        CHECK(f.valid[pole] == 1);
        CHECK(f.k1[pole] == doctest::Approx(1).epsilon(0.01));
        CHECK(f.k2[pole] == doctest::Approx(1).epsilon(0.01));
        CHECK(f.meanCurvature[pole] == doctest::Approx(1).epsilon(0.01));
        CHECK(f.gaussianCurvature[pole] == doctest::Approx(1).epsilon(0.01));
      }
      double error = 0;
      for (size_t v = 0; v < positions.size(); ++v) error += std::abs(0.5 * (f.k1[v] + f.k2[v]) - 1);
      // Edges of π/60 along the meridians: the fit's O(h²) error is ~2e-3 there.
      CHECK(error / double(positions.size()) < 4e-3);
    }
  }

  TEST_CASE("principal directions follow the torus' tube and its circles") {
    const SurfaceMesh& mesh = fixture(Surface::Torus, Layout::Jittered, 16000);
    for (PrincipalCurvatureMethod method : {PrincipalCurvatureMethod::Fit, PrincipalCurvatureMethod::Tensor}) {
      const CurvatureField f = estimateCurvature(mesh.positions, mesh.triangles, principalOnly(method));
      double misalignment = 0, worstLength = 0, worstOrthogonality = 0, worstTangency = 0;
      for (size_t v = 0; v < mesh.positions.size(); ++v) {
        const Vec3d p(mesh.positions[v]);
        const Vec3d around = geri::curvature_detail::normalizedOrZero(Vec3d(-p.y, p.x, 0));
        const Vec3d normal = exactNormal(Surface::Torus, p);
        const Vec3d d1(f.dir1[v]), d2(f.dir2[v]);
        worstLength = std::max({worstLength, std::abs(length(d1) - 1), std::abs(length(d2) - 1)});
        worstOrthogonality = std::max(worstOrthogonality, std::abs(dot(d1, d2)));
        worstTangency = std::max({worstTangency, std::abs(dot(d1, normal)), std::abs(dot(d2, normal))});
        // k1 = 1/r belongs to the tube's circle, k2 to the circle around the axis.
        misalignment += std::abs(dot(d1, around)) + (1 - std::abs(dot(d2, around)));
      }
      CHECK(worstLength < 1e-6);
      CHECK(worstOrthogonality < 1e-6);
      CHECK(worstTangency < 0.02);
      CHECK(misalignment / double(mesh.positions.size()) < 0.01);
    }
  }

  TEST_CASE("dihedral |H| and |κ1| + |κ2| on convex parts") {
    // ¼ Σ ‖e‖·|β| is ∫|H| only where H keeps its sign over the one-ring and the surface is convex;
    // on the torus' saddle-shaped inside it measures something else, so only K > 0 is checked.
    for (Surface s : {Surface::Sphere, Surface::Torus, Surface::Ellipsoid}) {
      CAPTURE(surfaceName(s));
      double e[3], sumError = 0;
      for (int i = 0; i < 3; ++i) {
        const SurfaceMesh& mesh = fixture(s, Layout::Regular, kSizes[i]);
        const CurvatureField f = estimateCurvature(mesh.positions, mesh.triangles, discreteOnly());
        double error = 0, sum = 0;
        size_t n = 0;
        for (size_t v = 0; v < mesh.positions.size(); ++v) {
          const ExactCurvature exact = exactAt(mesh, v);
          if (!(exact.gaussian() > 0.5)) continue;
          error += relativeError(f.absMeanCurvature[v], std::abs(exact.mean()));
          sum += relativeError(f.absPrincipalSum[v], std::abs(exact.k1) + std::abs(exact.k2));
          ++n;
        }
        e[i] = error / double(n);
        sumError = sum / double(n);
      }
      checkFalls("dihedral |H|", e, 0.6, 2e-3);
      CHECK(e[2] < 1e-3);
      CHECK(sumError < 1e-3);  // there |κ1| + |κ2| = 2|H|, so the same figure
    }
  }

  TEST_CASE("L1 and L2 norms of principal curvature on the unit sphere") {
    // ∫ |κ1| + |κ2| = 2·4π and (∫ κ1² + κ2²)^½ = √(8π).
    const SurfaceMesh& mesh = fixture(Surface::Sphere, Layout::Irregular, 16000);
    for (bool principal : {true, false}) {
      CurvatureOptions o;
      o.principal = principal;
      const CurvatureField f = estimateCurvature(mesh.positions, mesh.triangles, o);
      CHECK(f.principalL1 == doctest::Approx(8 * M_PI).epsilon(principal ? 2e-3 : 1e-3));
      CHECK(f.principalL2 == doctest::Approx(std::sqrt(8 * M_PI)).epsilon(principal ? 2e-3 : 5e-3));
    }
  }

  TEST_CASE("smoothing averages over the one-ring") {
    // On the sphere every field is constant, so averaging can only remove the noise of the
    // jittered mesh. Values stay where they are when there is nothing to smooth.
    const SurfaceMesh& mesh = fixture(Surface::Sphere, Layout::Irregular, 4000);
    CurvatureOptions raw = discreteOnly(), smoothed = discreteOnly();
    smoothed.smoothingIterations = 3;
    const Errors before = errorsOf(mesh, estimateCurvature(mesh.positions, mesh.triangles, raw));
    const Errors after = errorsOf(mesh, estimateCurvature(mesh.positions, mesh.triangles, smoothed));
    CHECK(after.mean < 0.5 * before.mean);
    CHECK(after.gaussian < 0.5 * before.gaussian);
    CurvatureOptions fit, fitSmoothed;
    fitSmoothed.smoothingIterations = 2;
    const CurvatureField a = estimateCurvature(mesh.positions, mesh.triangles, fit);
    const CurvatureField b = estimateCurvature(mesh.positions, mesh.triangles, fitSmoothed);
    for (size_t v = 0; v < mesh.positions.size(); v += 53) {
      CHECK(b.k1[v] >= b.k2[v]);
      CHECK(b.k1[v] == doctest::Approx(a.k1[v]).epsilon(0.01));
    }
  }

  TEST_CASE("boundaries and too few points: valid = 0 and no NaN") {
    // A single triangle: two neighbours, nothing to fit; discrete values exist but the fit does not.
    const std::vector<Vec3f> positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const std::vector<uint32_t> triangles = {0, 1, 2};
    CurvatureOptions all;
    all.affine = true;
    const CurvatureField f = estimateCurvature(positions, triangles, all);
    CHECK(allFinite(f));
    for (int v = 0; v < 3; ++v) {
      CHECK(f.valid[v] == 0);
      CHECK(f.k1[v] == 0);
      CHECK(f.affineGaussianCurvature[v] == 0);
      CHECK(f.affineNormal[v] == Vec3f());
    }
    // An isolated vertex and a degenerate triangle have no area: everything 0 and invalid.
    const std::vector<Vec3f> loose = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {5, 5, 5}};
    const CurvatureField g = estimateCurvature(loose, {0, 1, 2}, all);
    CHECK(allFinite(g));
    for (int v = 0; v < 4; ++v) {
      CHECK(g.valid[v] == 0);
      CHECK(g.meanCurvature[v] == 0);
      CHECK(g.gaussianCurvature[v] == 0);
    }
    // The paraboloid patch: finite everywhere; the rim never has affine structures, and vertices
    // near it are fitted from what there is.
    const SurfaceMesh& bowl = fixture(Surface::Paraboloid, Layout::Irregular, 4000);
    const CurvatureField b = estimateCurvature(bowl.positions, bowl.triangles, all);
    CHECK(allFinite(b));
    CurvatureOptions principal = principalOnly(PrincipalCurvatureMethod::Fit);
    const CurvatureField p = estimateCurvature(bowl.positions, bowl.triangles, principal);
    for (size_t v = 0; v < bowl.positions.size(); ++v) {
      if (bowl.fixed[v]) CHECK(b.valid[v] == 0);
      CHECK(p.valid[v] == 1);  // every rim vertex has at least 5 neighbours within two rings
    }
    // Empty input is an empty field.
    const CurvatureField empty = estimateCurvature({}, {}, all);
    CHECK(empty.valid.empty());
  }

  TEST_CASE("affine structures of spheres and ellipsoids (closed forms)") {
    // Sphere of radius r about c: ξ = −r^(−3/2)·(x − c), H_a = r^(−3/2), K_a = r^(−3). Ellipsoid
    // with semi-axes a, b, c (an affine sphere): ξ = −(abc)^(−1/2)·x, H_a = (abc)^(−1/2),
    // K_a = (abc)^(−1). ξ points inwards whichever way the triangles face.
    CurvatureOptions o;
    o.affine = true;
    for (Surface s : {Surface::Sphere, Surface::Ellipsoid}) {
      for (bool flip : {false, true}) {
        CAPTURE(surfaceName(s));
        CAPTURE(flip);
        SurfaceMesh mesh = fixture(s, Layout::Regular, 16000);
        const Vec3d centre = s == Surface::Sphere ? Vec3d(0.3, -0.2, 0.1) : Vec3d();
        const double r = 1.5;
        if (s == Surface::Sphere)
          for (Vec3f& p : mesh.positions) p = geri::curvature_detail::toVec3f(Vec3d(p) * r + centre);
        if (flip)
          for (size_t t = 0; t < mesh.triangles.size(); t += 3) std::swap(mesh.triangles[t + 1], mesh.triangles[t + 2]);
        const double scale = s == Surface::Sphere ? std::pow(r, 1.5)
                                                  : std::sqrt(kEllipsoidAxes[0] * kEllipsoidAxes[1] * kEllipsoidAxes[2]);
        const CurvatureField f = estimateCurvature(mesh.positions, mesh.triangles, o);
        double normalError = 0, meanError = 0, gaussianError = 0, principalError = 0;
        size_t n = 0;
        for (size_t v = 0; v < mesh.positions.size(); ++v) {
          if (!f.valid[v]) continue;
          const Vec3d exact = (Vec3d(mesh.positions[v]) - centre) * (-1 / scale);
          normalError += length(Vec3d(f.affineNormal[v]) - exact) / length(exact);
          meanError += std::abs(f.affineMeanCurvature[v] * scale - 1);
          gaussianError += std::abs(f.affineGaussianCurvature[v] * scale * scale - 1);
          principalError += std::abs(f.affineK1[v] * scale - 1) + std::abs(f.affineK2[v] * scale - 1);
          CHECK(f.affineK1[v] >= f.affineK2[v]);
          ++n;
        }
        CHECK(n == mesh.positions.size());
        // Measured: ξ 2.8e-5 / 5.0e-5, H_a 1.03e-2 / 1.25e-2, K_a 2.1e-2 / 2.5e-2 (sphere / ellipsoid).
        CHECK(normalError / double(n) < 2e-4);
        CHECK(meanError / double(n) < 2e-2);
        CHECK(gaussianError / double(n) < 4e-2);
        CHECK(principalError / double(n) < 5e-2);
      }
    }
  }

  // Mean relative errors of ξ, H_a and K_a against the closed forms of the unit sphere and the
  // ellipsoid (an affine sphere: ξ = −(abc)^(−1/2)·x, H_a = (abc)^(−1/2), K_a = (abc)^(−1)).
  struct AffineErrors {
    double normal = 0, mean = 0, gaussian = 0;
    size_t valid = 0;
  };
  AffineErrors affineErrors(const SurfaceMesh& mesh, Surface s, const CurvatureField& f) {
    const double abc = s == Surface::Sphere ? 1.0 : kEllipsoidAxes[0] * kEllipsoidAxes[1] * kEllipsoidAxes[2];
    AffineErrors e;
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      if (!f.valid[v]) continue;
      const Vec3d exact = Vec3d(mesh.positions[v]) * (-1 / std::sqrt(abc));
      e.normal += length(Vec3d(f.affineNormal[v]) - exact) / length(exact);
      e.mean += std::abs(f.affineMeanCurvature[v] * std::sqrt(abc) - 1);
      e.gaussian += std::abs(f.affineGaussianCurvature[v] * abc - 1);
      ++e.valid;
    }
    if (e.valid) {
      e.normal /= double(e.valid);
      e.mean /= double(e.valid);
      e.gaussian /= double(e.valid);
    }
    return e;
  }

  TEST_CASE("affine: the default estimator converges on regular and irregular meshes") {
    // The errors of H_a and K_a fall by at least 1.5× at each 4× refinement, irregular meshes
    // included (measured: H_a 0.10 → 0.024 → 0.010 on the regular sphere, 0.11 → 0.025 →
    // 0.013 on the irregular ellipsoid; ξ 7e-4 → 6e-5 → 3e-5 and 9e-3 → 3e-4 → 1e-4).
    CurvatureOptions o;
    o.affine = true;
    o.discrete = false;
    for (Surface s : {Surface::Sphere, Surface::Ellipsoid})
      for (Layout layout : {Layout::Regular, Layout::Irregular}) {
        CAPTURE(std::string(surfaceName(s)));
        CAPTURE(std::string(layoutName(layout)));
        AffineErrors previous;
        for (int vertices : {1000, 4000, 16000}) {
          CAPTURE(vertices);
          const SurfaceMesh& mesh = fixture(s, layout, vertices);
          const AffineErrors e = affineErrors(mesh, s, estimateCurvature(mesh.positions, mesh.triangles, o));
          CHECK(e.valid == mesh.positions.size());
          if (vertices > 1000) {
            // ξ is within a few times float rounding from 4k vertices on (5e-5): it still falls.
            CHECK(e.normal * (vertices == 4000 ? 1.5 : 1.0) < previous.normal);
            CHECK(e.mean * 1.5 < previous.mean);
            CHECK(e.gaussian * 1.5 < previous.gaussian);
          }
          previous = e;
        }
        CHECK(previous.normal < 2e-4);
        CHECK(previous.mean < 2e-2);
        CHECK(previous.gaussian < 4e-2);
      }
  }

  TEST_CASE("affine: the co-normal construction (with the tensor method) on a regular sphere") {
    // Vieira et al.'s least squares from ν = K^(−1/4)·N of the Rusinkiewicz tensor: it converges
    // on regular meshes only (measured at 16k: ξ 1.3e-3, H_a 6.5e-3, K_a 1.3e-2; on the irregular
    // sphere H_a stays near 0.1).
    CurvatureOptions o;
    o.affine = true;
    o.method = geri::PrincipalCurvatureMethod::Tensor;
    const SurfaceMesh& mesh = fixture(Surface::Sphere, Layout::Regular, 16000);
    const AffineErrors e = affineErrors(mesh, Surface::Sphere, estimateCurvature(mesh.positions, mesh.triangles, o));
    CHECK(e.valid == mesh.positions.size());
    CHECK(e.normal < 3e-3);
    CHECK(e.mean < 1.5e-2);
    CHECK(e.gaussian < 3e-2);
  }

  TEST_CASE("affine: the paraboloid is an improper affine sphere, ξ = (0, 0, 1), S_a = 0") {
    CurvatureOptions o;
    o.affine = true;
    const SurfaceMesh& bowl = fixture(Surface::Paraboloid, Layout::Regular, 16000);
    const CurvatureField f = estimateCurvature(bowl.positions, bowl.triangles, o);
    double normalError = 0, mean = 0, gaussian = 0;
    size_t n = 0;
    for (size_t v = 0; v < bowl.positions.size(); ++v) {
      if (!bowl.measured[v]) continue;
      REQUIRE(f.valid[v] == 1);
      normalError += length(Vec3d(f.affineNormal[v]) - Vec3d(0, 0, 1));
      mean += std::abs(f.affineMeanCurvature[v]);
      gaussian += std::abs(f.affineGaussianCurvature[v]);
      ++n;
    }
    CHECK(normalError / double(n) < 5e-4);
    CHECK(mean / double(n) < 8e-3);
    CHECK(gaussian / double(n) < 1e-4);
  }

  TEST_CASE("affine: undefined (0, valid = 0) where K ≤ 0 and on boundaries") {
    CurvatureOptions o;
    o.affine = true;
    const SurfaceMesh& torus = fixture(Surface::Torus, Layout::Jittered, 4000);
    const CurvatureField f = estimateCurvature(torus.positions, torus.triangles, o);
    CHECK(allFinite(f));
    size_t outside = 0, outsideValid = 0;
    for (size_t v = 0; v < torus.positions.size(); ++v) {
      const ExactCurvature exact = exactAt(torus, v);
      if (exact.gaussian() < -0.1) {
        CHECK(f.valid[v] == 0);
        CHECK(f.affineMeanCurvature[v] == 0);
        CHECK(f.affineGaussianCurvature[v] == 0);
        CHECK(f.affineK1[v] == 0);
        CHECK(f.affineNormal[v] == Vec3f());
      }
      if (exact.gaussian() > 0.5) {
        ++outside;
        outsideValid += f.valid[v];
      }
    }
    CHECK(outsideValid > 0.95 * double(outside));
  }

  TEST_CASE("affine: equi-affine invariance of ξ and K_a") {
    // Under x ↦ A·x with det A = 1, ξ maps as A·ξ and K_a, H_a stay put; the estimates do so up to
    // their discretisation error, which grows as A stretches the triangles (spectral radius σ).
    CurvatureOptions o;
    o.affine = true;
    o.discrete = false;
    const SurfaceMesh& mesh = fixture(Surface::Ellipsoid, Layout::Regular, 16000);
    const CurvatureField base = estimateCurvature(mesh.positions, mesh.triangles, o);
    Random random(7);
    // Measured: E_ξ 8.7e-5, 6.3e-5, 3.2e-4, 5.8e-4 and E_Ka 0.023, 0.014, 0.063, 0.090.
    const double sigmas[4] = {1.5, 2.0, 4.0, 8.0};
    const double normalBounds[4] = {3e-4, 3e-4, 1e-3, 2e-3}, gaussianBounds[4] = {0.05, 0.05, 0.12, 0.2};
    for (int i = 0; i < 4; ++i) {
      CAPTURE(sigmas[i]);
      double a[9];
      equiAffine(random, sigmas[i], a);
      std::vector<Vec3f> mapped(mesh.positions.size());
      for (size_t v = 0; v < mapped.size(); ++v)
        mapped[v] = geri::curvature_detail::toVec3f(apply(a, Vec3d(mesh.positions[v])));
      const CurvatureField moved = estimateCurvature(mapped, mesh.triangles, o);
      double normalError = 0, gaussianError = 0, meanError = 0;
      size_t n = 0;
      for (size_t v = 0; v < mapped.size(); ++v) {
        if (!base.valid[v] || !moved.valid[v]) continue;
        const Vec3d expected = apply(a, Vec3d(base.affineNormal[v]));
        normalError += length(Vec3d(moved.affineNormal[v]) - expected) / length(expected);
        gaussianError += std::abs(moved.affineGaussianCurvature[v] - base.affineGaussianCurvature[v]) /
                         std::abs(base.affineGaussianCurvature[v]);
        meanError += std::abs(moved.affineMeanCurvature[v] - base.affineMeanCurvature[v]) /
                     std::abs(base.affineMeanCurvature[v]);
        ++n;
      }
      CHECK(n > 0.99 * double(mapped.size()));
      CHECK(normalError / double(n) < normalBounds[i]);
      CHECK(gaussianError / double(n) < gaussianBounds[i]);
      CHECK(meanError / double(n) < 0.5 * gaussianBounds[i]);
    }
  }

  TEST_CASE("the thread count does not change a bit of the result") {
    const SurfaceMesh& mesh = fixture(Surface::Torus, Layout::Irregular, 4000);
    CurvatureOptions o;
    o.affine = true;
    o.smoothingIterations = 1;
    const CurvatureField parallel = estimateCurvature(mesh.positions, mesh.triangles, o);
    CurvatureField serial;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      serial = estimateCurvature(mesh.positions, mesh.triangles, o);
    }
    CHECK(parallel.k1 == serial.k1);
    CHECK(parallel.meanCurvature == serial.meanCurvature);
    CHECK(parallel.affineGaussianCurvature == serial.affineGaussianCurvature);
    CHECK(parallel.valid == serial.valid);
    CHECK(parallel.principalL2 == serial.principalL2);
  }

  TEST_CASE("bad input and options are rejected") {
    const std::vector<Vec3f> positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    CHECK_THROWS_AS(estimateCurvature(positions, {0, 1}), geri::InputError);
    CHECK_THROWS_AS(estimateCurvature(positions, {0, 1, 3}), geri::InputError);
    CurvatureOptions rings;
    rings.rings = 3;
    CHECK_THROWS_AS(estimateCurvature(positions, {0, 1, 2}, rings), geri::InputError);
    CurvatureOptions smoothing;
    smoothing.smoothingIterations = -1;
    CHECK_THROWS_AS(estimateCurvature(positions, {0, 1, 2}, smoothing), geri::InputError);
  }
}
