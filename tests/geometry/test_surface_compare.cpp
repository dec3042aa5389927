// compareSurfaces() and its parts on fixtures built here (unit cube, icosphere, square, tent,
// random triangle soups): exact point–triangle distance and BVH queries against brute force,
// analytic Hausdorff / RMS / normal / curvature figures, and independence of the thread count.
#include "geri/core/error.h"
#include "geri/geometry/surface_compare.h"

#include "common/point_triangle_distance.h"
#include "compare/surface_compare_internal.h"
#include "spatial/triangle_bvh.h"

#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <utility>
#include <vector>

namespace {

using geri::PolygonMesh;
using geri::SurfaceCompareOptions;
using geri::SurfaceDistance;
using geri::Vec3f;
namespace detail = geri::detail;
using detail::Vec3d;

// Flips every face whose normal points against `outward(centroid)`.
template <class Outward>
void orient(PolygonMesh& m, Outward outward) {
  size_t c = 0;
  for (uint32_t n : m.faceSizes) {
    Vec3f normal{0.0f}, centroid{0.0f};
    for (uint32_t i = 0; i < n; ++i) {
      const Vec3f& p = m.positions[m.faceIndices[c + i]];
      normal += geri::cross(p, m.positions[m.faceIndices[c + (i + 1) % n]]);
      centroid += p / float(n);
    }
    if (geri::dot(normal, outward(centroid)) < 0)
      std::reverse(m.faceIndices.begin() + long(c), m.faceIndices.begin() + long(c + n));
    c += n;
  }
}

// The cube [0, 1]^3 shifted by `offset`: 8 shared vertices (bit 1: x, 2: y, 4: z), 6 outward quads.
PolygonMesh unitCube(Vec3f offset = {}) {
  PolygonMesh m;
  for (int i = 0; i < 8; ++i) m.positions.push_back(Vec3f(i & 1 ? 1.f : 0.f, i & 2 ? 1.f : 0.f, i & 4 ? 1.f : 0.f) + offset);
  m.faceSizes.assign(6, 4);
  m.faceIndices = {0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5};
  const Vec3f centre = offset + Vec3f(0.5f);
  orient(m, [&](const Vec3f& c) { return c - centre; });
  return m;
}

// An icosahedron subdivided `levels` times (each triangle into four), projected onto the sphere
// of radius r about the origin; outward triangles.
PolygonMesh icosphere(int levels, float r) {
  const double phi = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3d> p = {{-1, phi, 0}, {1, phi, 0},  {-1, -phi, 0}, {1, -phi, 0}, {0, -1, phi}, {0, 1, phi},
                          {0, -1, -phi}, {0, 1, -phi}, {phi, 0, -1},  {phi, 0, 1},  {-phi, 0, -1}, {-phi, 0, 1}};
  std::vector<uint32_t> t = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2,
                             10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5,
                             2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  const auto unit = [](const Vec3d& v) { return v * (1 / detail::length(v)); };
  for (Vec3d& v : p) v = unit(v);
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoint;
    const auto mid = [&](uint32_t a, uint32_t b) {
      auto [it, inserted] = midpoint.try_emplace({std::min(a, b), std::max(a, b)}, uint32_t(p.size()));
      if (inserted) p.push_back(unit((p[a] + p[b]) * 0.5));
      return it->second;
    };
    std::vector<uint32_t> next;
    for (size_t f = 0; f < t.size(); f += 3) {
      const uint32_t a = t[f], b = t[f + 1], c = t[f + 2], ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    t = std::move(next);
  }
  PolygonMesh m;
  for (const Vec3d& v : p) m.positions.push_back(Vec3f(float(v.x * r), float(v.y * r), float(v.z * r)));
  m.faceIndices = t;
  m.faceSizes.assign(t.size() / 3, 3);
  orient(m, [](const Vec3f& c) { return c; });
  return m;
}

// The square [-1, 1]^2 in the XZ plane, normal +Y.
PolygonMesh square() {
  PolygonMesh m;
  m.positions = {{-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}};
  m.faceSizes = {4};
  m.faceIndices = {0, 1, 2, 3};
  orient(m, [](const Vec3f&) { return Vec3f(0, 1, 0); });
  return m;
}

// Over the same square, a tent: two slopes at 45° meeting in a ridge at x = 0, height 1; normals up.
PolygonMesh tent() {
  PolygonMesh m;
  m.positions = {{-1, 0, -1}, {-1, 0, 1}, {0, 1, -1}, {0, 1, 1}, {1, 0, -1}, {1, 0, 1}};
  m.faceSizes = {4, 4};
  m.faceIndices = {0, 1, 3, 2, 2, 3, 5, 4};
  orient(m, [](const Vec3f&) { return Vec3f(0, 1, 0); });
  return m;
}

double diagonalOf(const PolygonMesh& m) {
  Vec3f lo(INFINITY), hi(-INFINITY);
  for (const Vec3f& p : m.positions) lo = geri::min(lo, p), hi = geri::max(hi, p);
  return detail::length(Vec3d(hi) - Vec3d(lo));
}

// The reference the region method must match: the plane projection when it falls inside, else
// the nearest of the three clamped edge projections.
double bruteForceDistanceSquared(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  double best = INFINITY;
  const Vec3d n = detail::cross(b - a, c - a);
  const Vec3d q = p - n * (detail::dot(p - a, n) / detail::dot(n, n));
  const double wa = detail::dot(detail::cross(b - q, c - q), n), wb = detail::dot(detail::cross(c - q, a - q), n),
               wc = detail::dot(detail::cross(a - q, b - q), n);
  if (wa >= 0 && wb >= 0 && wc >= 0) best = detail::dot(p - q, p - q);
  const std::array<std::pair<Vec3d, Vec3d>, 3> edges = {{{a, b}, {b, c}, {c, a}}};
  for (const auto& [s, e] : edges) {
    const double t = std::clamp(detail::dot(p - s, e - s) / detail::dot(e - s, e - s), 0.0, 1.0);
    const Vec3d x = s + (e - s) * t;
    best = std::min(best, detail::dot(p - x, p - x));
  }
  return best;
}

Vec3d randomPoint(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  const double x = u(rng), y = u(rng), z = u(rng);
  return {x, y, z};
}

bool sameBits(const SurfaceDistance& x, const SurfaceDistance& y) {
  return x.diagonal == y.diagonal && x.hausdorff == y.hausdorff && x.forwardHausdorff == y.forwardHausdorff &&
         x.backwardHausdorff == y.backwardHausdorff && x.rms == y.rms &&
         x.meanNormalDeviation == y.meanNormalDeviation && x.meanCurvatureDifference == y.meanCurvatureDifference;
}

}  // namespace

TEST_SUITE("surface_compare") {

TEST_CASE("point-triangle distance matches brute force in every Voronoi region") {
  std::mt19937 rng(7);
  std::map<detail::TriangleRegion, int> seen;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vec3d a = randomPoint(rng, -1, 1), b = randomPoint(rng, -1, 1), c = randomPoint(rng, -1, 1);
    const Vec3d p = randomPoint(rng, -2, 2);
    const detail::TrianglePoint t = detail::closestPointOnTriangle(p, a, b, c);
    const Vec3d d = p - t.point;
    // Both are exact up to rounding of O(1) coordinates: 1e-9 is many ulps, far below any region error.
    REQUIRE(detail::dot(d, d) == doctest::Approx(bruteForceDistanceSquared(p, a, b, c)).epsilon(1e-9));
    const Vec3d fromBarycentrics = a * t.u + b * t.v + c * t.w;
    CHECK(detail::length(fromBarycentrics - t.point) < 1e-12);
    CHECK(t.u >= -1e-12);
    CHECK(t.v >= -1e-12);
    CHECK(t.w >= -1e-12);
    ++seen[t.region];
  }
  for (auto region : {detail::TriangleRegion::VertexA, detail::TriangleRegion::VertexB, detail::TriangleRegion::VertexC,
                      detail::TriangleRegion::EdgeAB, detail::TriangleRegion::EdgeBC, detail::TriangleRegion::EdgeCA,
                      detail::TriangleRegion::Face})
    CHECK(seen[region] > 100);
}

TEST_CASE("point-triangle distance on degenerate triangles stays finite") {
  const Vec3d a{0, 0, 0}, b{1, 0, 0}, p{0.5, 1, 0};
  const detail::TrianglePoint t = detail::closestPointOnTriangle(p, a, b, Vec3d{2, 0, 0});  // collinear
  CHECK(detail::length(p - t.point) == doctest::Approx(1.0));
  const detail::TrianglePoint u = detail::closestPointOnTriangle(p, a, a, a);  // a point
  CHECK(detail::length(p - u.point) == doctest::Approx(std::sqrt(1.25)));
}

TEST_CASE("BVH nearest point equals brute force over a random triangle soup") {
  std::mt19937 rng(11);
  std::vector<Vec3f> positions;
  std::vector<uint32_t> triangles;
  for (uint32_t t = 0; t < 3000; ++t) {
    const Vec3d centre = randomPoint(rng, 0, 1);
    for (int j = 0; j < 3; ++j) {
      const Vec3d v = centre + randomPoint(rng, -0.05, 0.05);
      positions.push_back(Vec3f(float(v.x), float(v.y), float(v.z)));
      triangles.push_back(t * 3 + uint32_t(j));
    }
  }
  const detail::TriangleBvh bvh(positions, triangles);
  for (int q = 0; q < 500; ++q) {
    const Vec3d p = randomPoint(rng, -0.5, 1.5);
    double best = INFINITY;
    for (size_t t = 0; t < triangles.size(); t += 3) {
      const detail::TrianglePoint x = detail::closestPointOnTriangle(
          p, Vec3d(positions[triangles[t]]), Vec3d(positions[triangles[t + 1]]), Vec3d(positions[triangles[t + 2]]));
      best = std::min(best, detail::dot(p - x.point, p - x.point));
    }
    const detail::NearestPoint n = bvh.nearest(p);
    REQUIRE(n.distanceSquared == best);  // the same exact per-triangle test, so the same minimum
    const uint32_t* v = &triangles[size_t(n.triangle) * 3];
    const Vec3d x = Vec3d(positions[v[0]]) * n.u + Vec3d(positions[v[1]]) * n.v + Vec3d(positions[v[2]]) * n.w;
    CHECK(detail::length(x - n.point) < 1e-12);
  }
}

TEST_CASE("discrete |k1|+|k2| of a fine sphere is 2/r at its vertices") {
  for (float r : {1.0f, 2.5f}) {
    const PolygonMesh m = icosphere(5, r);
    const std::vector<double> c = geri::surface_compare_detail::vertexAbsoluteCurvatures(m.positions, m.faceIndices);
    std::vector<int> valence(m.positions.size(), 0);
    for (uint32_t v : m.faceIndices) ++valence[v];
    double worstRegular = 0, worstIrregular = 0, meanError = 0;
    for (size_t v = 0; v < c.size(); ++v) {
      const double error = std::abs(c[v] * r / 2 - 1);
      (valence[v] == 6 ? worstRegular : worstIrregular) = std::max(valence[v] == 6 ? worstRegular : worstIrregular, error);
      meanError += error / double(c.size());
    }
    // Level 5 (20480 faces): the valence-6 vertices agree within 0.3%; the 12 valence-5 ones
    // stay ~15% off at every level (¼Σ‖e‖|β| over a barycentric area does not converge at
    // irregular vertices), which the mean over 10242 vertices hardly sees.
    CHECK(worstRegular < 0.005);
    CHECK(worstIrregular < 0.16);
    CHECK(meanError < 0.001);
  }
}

TEST_CASE("curvature of a flat grid is zero inside and at the boundary") {
  PolygonMesh m = square();
  const std::vector<double> c = geri::surface_compare_detail::vertexAbsoluteCurvatures(m.positions, {0, 1, 2, 0, 2, 3});
  for (double k : c) CHECK(k == doctest::Approx(0.0).epsilon(1e-12));
}

TEST_CASE("identical meshes differ by nothing") {
  for (const PolygonMesh& m : {unitCube(), icosphere(3, 1.0f)}) {
    SurfaceCompareOptions options;
    options.samplesPerSurface = 20000;
    const SurfaceDistance d = geri::compareSurfaces(m, m, options);
    CHECK(d.diagonal == doctest::Approx(diagonalOf(m)));
    // Samples are rebuilt from barycentrics and re-projected: rounding of O(1) coordinates only.
    CHECK(d.hausdorff < 1e-12);
    CHECK(d.rms < 1e-12);
    CHECK(d.meanNormalDeviation < 1e-6);
    CHECK(d.meanCurvatureDifference < 1e-9);
  }
}

TEST_CASE("unit cube against itself shifted by t along x") {
  const float t = 0.25f;
  const SurfaceDistance d = geri::compareSurfaces(unitCube(), unitCube({t, 0, 0}));
  const double diagonal = std::sqrt(3.0);
  CHECK(d.diagonal == doctest::Approx(diagonal));
  // The face x = 0 of the first cube lies entirely at distance t, vertices included.
  CHECK(d.hausdorff == doctest::Approx(t / diagonal).epsilon(1e-12));
  CHECK(d.forwardHausdorff == doctest::Approx(t / diagonal).epsilon(1e-12));
  CHECK(d.backwardHausdorff == doctest::Approx(t / diagonal).epsilon(1e-12));
  // Per unit face of one direction (the other is its mirror image): the outside face x = 0
  // contributes t², the inside face x = 1 ∫∫ min(t, distance to the square's edge)² =
  // t² − 8t³/3 + 2t⁴, the four side faces each ∫₀ᵗ (t − x)² dx = t³/3. Total area 6:
  // RMS² = (2t² − 4t³/3 + 2t⁴) / 6.
  const double tt = t;
  const double rms = std::sqrt((2 * tt * tt - 4 * tt * tt * tt / 3 + 2 * tt * tt * tt * tt) / 6) / diagonal;
  // 2·200000 stratified samples: the estimate's relative error is well below 0.5%.
  CHECK(d.rms == doctest::Approx(rms).epsilon(5e-3));
}

TEST_CASE("spheres of radius r and r + delta are delta apart") {
  const float r = 1.0f, delta = 0.05f;
  const PolygonMesh inner = icosphere(5, r), outer = icosphere(5, r + delta);
  SurfaceCompareOptions options;
  options.samplesPerSurface = 50000;
  const SurfaceDistance d = geri::compareSurfaces(inner, outer, options);
  // Attained at the vertices (same directions on both); float positions round to ~1e-7.
  CHECK(d.hausdorff * d.diagonal == doctest::Approx(delta).epsilon(1e-5));
  // Face interiors sit below their vertices by at most r(1 − cos(edge/2·…)) ≈ 1e-4 r, scaled by δ/r.
  CHECK(d.rms * d.diagonal == doctest::Approx(delta).epsilon(1e-3));
  CHECK(d.meanNormalDeviation < 0.1);  // same tessellation: nearest faces are the matching ones
}

TEST_CASE("normal deviation: flat square against a 45-degree tent, and against itself flipped") {
  const SurfaceDistance d = geri::compareSurfaces(square(), tent());
  CHECK(d.meanNormalDeviation == doctest::Approx(45.0).epsilon(1e-9));
  PolygonMesh flipped = square();
  std::reverse(flipped.faceIndices.begin(), flipped.faceIndices.end());
  CHECK(geri::compareSurfaces(square(), flipped).meanNormalDeviation == doctest::Approx(180.0));
}

TEST_CASE("curvature difference of concentric spheres of radius 1 and 2") {
  const PolygonMesh small = icosphere(5, 1.0f), large = icosphere(5, 2.0f);
  SurfaceCompareOptions options;
  options.samplesPerSurface = 50000;
  const SurfaceDistance d = geri::compareSurfaces(small, large, options);
  // |κ1|+|κ2| is 2/1 on the small sphere and 2/2 on the large one at every nearest pair, so
  // the mean |2 − 1| times the small sphere's diagonal; 1% covers the discretisation error
  // (0.3% at regular vertices, 15% at the 12 irregular ones, which few samples reach).
  CHECK(d.meanCurvatureDifference == doctest::Approx(1.0 * d.diagonal).epsilon(0.01));
}

TEST_CASE("results do not depend on the thread count") {
  PolygonMesh a = icosphere(4, 1.0f), b = icosphere(4, 1.0f);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> noise(-0.01f, 0.01f);
  for (Vec3f& p : b.positions) p += Vec3f(noise(rng), noise(rng), noise(rng));
  SurfaceCompareOptions options;
  options.samplesPerSurface = 30000;
  SurfaceDistance one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = geri::compareSurfaces(a, b, options);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = geri::compareSurfaces(a, b, options);
  }
  CHECK(sameBits(one, two));
  CHECK(one.hausdorff > 0);
  options.seed = 2;
  CHECK(!sameBits(one, geri::compareSurfaces(a, b, options)));  // the seed is honoured
}

TEST_CASE("bad input is an InputError") {
  PolygonMesh empty;
  CHECK_THROWS_AS(geri::compareSurfaces(empty, unitCube()), geri::InputError);
  PolygonMesh flat;
  flat.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.faceSizes = {3};
  flat.faceIndices = {0, 1, 2};
  CHECK_THROWS_AS(geri::compareSurfaces(unitCube(), flat), geri::InputError);
  SurfaceCompareOptions none;
  none.samplesPerSurface = 0;
  CHECK_THROWS_AS(geri::compareSurfaces(unitCube(), unitCube(), none), geri::InputError);
}

}  // TEST_SUITE
