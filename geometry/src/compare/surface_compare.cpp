// compareSurfaces(): Metro (Cignoni, Rocchini & Scopigno 1998, "Metro: measuring error on
// simplified surfaces") — area-uniform samples plus every vertex of each surface, each matched
// to its nearest point on the other surface through an AABB tree.
#include "geri/geometry/surface_compare.h"

#include "compare/surface_compare_internal.h"

#include "common/vec3d.h"
#include "spatial/triangle_bvh.h"

#include "geri/core/error.h"
#include "geri/geometry/curvature.h"
#include "geri/geometry/mesh_ops.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

namespace geri {

namespace surface_compare_detail {

std::vector<double> vertexAbsoluteCurvatures(const std::vector<Vec3f>& positions,
                                             const std::vector<uint32_t>& triangles) {
  CurvatureOptions options;
  options.principal = false;  // the discrete integrals are all |κ1| + |κ2| needs
  return estimateCurvature(positions, triangles, options).absPrincipalSum;
}

}  // namespace surface_compare_detail

namespace {

using namespace surface_compare_detail;
using detail::NearestPoint;
using detail::TriangleBvh;
using detail::Vec3d;
using detail::cross;
using detail::dot;
using detail::length;

// One surface as the comparison sees it: triangles of positive area, their unit normals, the
// cumulative areas that pick a triangle for a sample, and |κ1|+|κ2| per vertex.
struct Surface {
  std::vector<Vec3f> positions;
  std::vector<uint32_t> triangles;
  std::vector<Vec3d> normals;
  std::vector<double> cumulativeArea;  // cumulativeArea[t] = area of triangles 0..t
  std::vector<double> curvature;
  std::vector<uint32_t> vertexTriangle;  // a triangle using each vertex, or kNone
  static constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

  double totalArea() const { return cumulativeArea.empty() ? 0.0 : cumulativeArea.back(); }
};

Surface prepareSurface(const PolygonMesh& mesh, const char* which) {
  // Positions and faces only: attribute seams would split vertices and cut the curvature's
  // one-rings apart.
  PolygonMesh bare;
  bare.positions = mesh.positions;
  bare.faceSizes = mesh.faceSizes;
  bare.faceIndices = mesh.faceIndices;
  const TriangleMesh triangulated = toTriangleMesh(bare);

  Surface s;
  s.positions = triangulated.positions;
  double area = 0;
  for (size_t t = 0; t < triangulated.triangleCount(); ++t) {
    const uint32_t* v = &triangulated.triangles[t * 3];
    const Vec3d p0(s.positions[v[0]]), p1(s.positions[v[1]]), p2(s.positions[v[2]]);
    const Vec3d n = cross(p1 - p0, p2 - p0);
    const double l = length(n);
    if (!(l > 0)) continue;  // zero area: no samples land on it, and it has no normal
    s.triangles.insert(s.triangles.end(), v, v + 3);
    s.normals.push_back(n * (1 / l));
    area += l / 2;
    s.cumulativeArea.push_back(area);
  }
  if (s.triangles.empty())
    throw InputError({"", 0, 0, std::string("surface ") + which}, "has no faces of positive area to compare");
  s.curvature = vertexAbsoluteCurvatures(s.positions, s.triangles);
  s.vertexTriangle.assign(s.positions.size(), Surface::kNone);
  for (size_t t = s.triangles.size() / 3; t-- > 0;)
    for (size_t j = 0; j < 3; ++j) s.vertexTriangle[s.triangles[t * 3 + j]] = uint32_t(t);
  return s;
}

uint64_t splitMix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double uniform01(uint64_t key) { return double(splitMix64(key) >> 11) * 0x1.0p-53; }

struct SampleResult {
  double distance = 0, normalDegrees = 0, curvatureDifference = 0;
};

// Distances from `from`'s samples (area samples first, then vertices) to `to`. Each sample's
// random numbers are keyed by (seed, direction, sample index), never by thread.
std::vector<SampleResult> sampleDirection(const Surface& from, const Surface& to, const TriangleBvh& toBvh,
                                          size_t areaSamples, uint64_t seed, uint64_t direction, double diagonal) {
  const size_t vertexCount = from.positions.size();
  std::vector<SampleResult> results(areaSamples + vertexCount);
  const double total = from.totalArea();
  const uint64_t base = splitMix64(splitMix64(seed) ^ direction);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, results.size(), 512), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      uint32_t triangle;
      double u, v, w;
      if (i < areaSamples) {
        // Stratified over the cumulative area: sample i draws from the i-th of n equal slices.
        const uint64_t key = splitMix64(base + i);
        const double target = (double(i) + uniform01(key + 1)) / double(areaSamples) * total;
        const size_t t = size_t(std::upper_bound(from.cumulativeArea.begin(), from.cumulativeArea.end(), target) -
                                from.cumulativeArea.begin());
        triangle = uint32_t(std::min(t, from.cumulativeArea.size() - 1));
        const double root = std::sqrt(uniform01(key + 2)), r2 = uniform01(key + 3);
        u = 1 - root, v = root * (1 - r2), w = root * r2;  // uniform over the triangle
      } else {
        const size_t vertex = i - areaSamples;
        triangle = from.vertexTriangle[vertex];
        if (triangle == Surface::kNone) {
          results[i].distance = -1;  // unused vertex: no sample
          continue;
        }
        u = from.triangles[size_t(triangle) * 3] == vertex ? 1 : 0;
        v = from.triangles[size_t(triangle) * 3 + 1] == vertex ? 1 : 0;
        w = 1 - u - v;
      }
      const uint32_t* fv = &from.triangles[size_t(triangle) * 3];
      const Vec3d p = Vec3d(from.positions[fv[0]]) * u + Vec3d(from.positions[fv[1]]) * v +
                      Vec3d(from.positions[fv[2]]) * w;
      const NearestPoint q = toBvh.nearest(p);
      const uint32_t* tv = &to.triangles[size_t(q.triangle) * 3];
      const Vec3d& n1 = from.normals[triangle];
      const Vec3d& n2 = to.normals[q.triangle];
      const double curvatureHere =
          from.curvature[fv[0]] * u + from.curvature[fv[1]] * v + from.curvature[fv[2]] * w;
      const double curvatureThere =
          to.curvature[tv[0]] * q.u + to.curvature[tv[1]] * q.v + to.curvature[tv[2]] * q.w;
      results[i].distance = std::sqrt(q.distanceSquared);
      results[i].normalDegrees = std::atan2(length(cross(n1, n2)), dot(n1, n2)) * (180 / M_PI);
      results[i].curvatureDifference = std::abs(curvatureHere - curvatureThere) * diagonal;
    }
  });
  return results;
}

}  // namespace

SurfaceDistance compareSurfaces(const PolygonMesh& a, const PolygonMesh& b, const SurfaceCompareOptions& options) {
  if (options.samplesPerSurface == 0)
    throw InputError({"", 0, 0, "samplesPerSurface"}, "must be at least 1 (the means are over area samples)");
  Vec3f lo(INFINITY), hi(-INFINITY);
  for (const Vec3f& p : a.positions) lo = min(lo, p), hi = max(hi, p);
  const double diagonal = a.positions.empty() ? 0.0 : length(Vec3d(hi) - Vec3d(lo));

  Surface surfaceA, surfaceB;
  tbb::parallel_invoke([&] { surfaceA = prepareSurface(a, "a"); }, [&] { surfaceB = prepareSurface(b, "b"); });
  std::unique_ptr<TriangleBvh> bvhA, bvhB;
  tbb::parallel_invoke([&] { bvhA = std::make_unique<TriangleBvh>(surfaceA.positions, surfaceA.triangles); },
                       [&] { bvhB = std::make_unique<TriangleBvh>(surfaceB.positions, surfaceB.triangles); });

  const size_t n = options.samplesPerSurface;
  const std::vector<SampleResult> forward = sampleDirection(surfaceA, surfaceB, *bvhB, n, options.seed, 0, diagonal);
  const std::vector<SampleResult> backward = sampleDirection(surfaceB, surfaceA, *bvhA, n, options.seed, 1, diagonal);

  // Reduced in sample order, so the sums do not depend on how the samples were scheduled.
  SurfaceDistance result;
  result.diagonal = diagonal;
  double squares = 0, degrees = 0, curvature = 0;
  const auto reduce = [&](const std::vector<SampleResult>& samples, double& maximum) {
    for (size_t i = 0; i < samples.size(); ++i) {
      maximum = std::max(maximum, samples[i].distance);
      if (i >= n) continue;  // vertex samples: the maximum only
      squares += samples[i].distance * samples[i].distance;
      degrees += samples[i].normalDegrees;
      curvature += samples[i].curvatureDifference;
    }
  };
  double forwardMax = 0, backwardMax = 0;
  reduce(forward, forwardMax);
  reduce(backward, backwardMax);
  const double unit = diagonal > 0 ? 1 / diagonal : 0.0;
  result.forwardHausdorff = forwardMax * unit;
  result.backwardHausdorff = backwardMax * unit;
  result.hausdorff = std::max(forwardMax, backwardMax) * unit;
  result.rms = std::sqrt(squares / double(2 * n)) * unit;
  result.meanNormalDeviation = degrees / double(2 * n);
  result.meanCurvatureDifference = curvature / double(2 * n);
  return result;
}

}  // namespace geri
