// compareSurfaces(): Metro (Cignoni, Rocchini & Scopigno 1998, "Metro: measuring error on
// simplified surfaces") — area-uniform samples plus every vertex of each surface, each matched
// to its nearest point on the other surface through an AABB tree.
#include "geri/geometry/surface_compare.h"

#include "surface_compare_internal.h"

#include "geri/core/error.h"
#include "geri/geometry/curvature.h"
#include "geri/geometry/mesh_ops.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

namespace geri {

namespace surface_compare_detail {

namespace {

TrianglePoint at(const Vec3d& a, const Vec3d& b, const Vec3d& c, double u, double v, double w, TriangleRegion r) {
  TrianglePoint t;
  t.point = a * u + b * v + c * w;
  t.u = u, t.v = v, t.w = w;
  t.region = r;
  return t;
}

// t·(b − a) + a as barycentrics of the edge, t clamped to [0, 1]; a zero-length edge gives a.
double segmentParameter(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double l2 = dot(ab, ab);
  return l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
}

}  // namespace

TrianglePoint closestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return at(a, b, c, 1, 0, 0, TriangleRegion::VertexA);

  const Vec3d bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return at(a, b, c, 0, 1, 0, TriangleRegion::VertexB);

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 - d3 > 0 ? d1 / (d1 - d3) : 0.0;
    return at(a, b, c, 1 - v, v, 0, TriangleRegion::EdgeAB);
  }

  const Vec3d cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return at(a, b, c, 0, 0, 1, TriangleRegion::VertexC);

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 - d6 > 0 ? d2 / (d2 - d6) : 0.0;
    return at(a, b, c, 1 - w, 0, w, TriangleRegion::EdgeCA);
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    const double w = den > 0 ? (d4 - d3) / den : 0.0;
    return at(a, b, c, 0, 1 - w, w, TriangleRegion::EdgeBC);
  }

  const double sum = va + vb + vc;
  if (!(sum > 0)) {
    // Collinear corners reaching the face case through rounding: the nearest of the three edges.
    const double tab = segmentParameter(p, a, b), tbc = segmentParameter(p, b, c), tca = segmentParameter(p, c, a);
    const TrianglePoint e[3] = {at(a, b, c, 1 - tab, tab, 0, TriangleRegion::EdgeAB),
                                at(a, b, c, 0, 1 - tbc, tbc, TriangleRegion::EdgeBC),
                                at(a, b, c, tca, 0, 1 - tca, TriangleRegion::EdgeCA)};
    int best = 0;
    double bestD2 = INFINITY;
    for (int i = 0; i < 3; ++i) {
      const Vec3d d = p - e[i].point;
      if (dot(d, d) < bestD2) bestD2 = dot(d, d), best = i;
    }
    return e[best];
  }
  const double v = vb / sum, w = vc / sum;
  return at(a, b, c, 1 - v - w, v, w, TriangleRegion::Face);
}

namespace {

// Node count of a median-split subtree over n triangles, for n and n + 1 at once: both halves
// of n and n + 1 are ⌊n/2⌋ or ⌊n/2⌋ + 1, so one O(log n) recursion gives the pair.
std::pair<uint32_t, uint32_t> subtreeNodesPair(uint32_t n) {
  const uint32_t leaf = TriangleBvh::kLeafTriangles;
  if (n + 1 <= leaf) return {1, 1};
  const uint32_t k = n / 2;
  const auto [fk, fk1] = subtreeNodesPair(k);
  const uint32_t fn = n <= leaf ? 1 : (n % 2 == 0 ? 1 + 2 * fk : 1 + fk + fk1);
  const uint32_t fn1 = n % 2 == 0 ? 1 + fk + fk1 : 1 + 2 * fk1;  // n + 1 > leaf here
  return {fn, fn1};
}

uint32_t subtreeNodes(uint32_t n) { return subtreeNodesPair(n).first; }

constexpr uint32_t kParallelBuildTriangles = 8192;

}  // namespace

TriangleBvh::TriangleBvh(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& triangles) {
  const uint32_t n = uint32_t(triangles.size() / 3);
  std::vector<BuildTriangle> build(n);
  corners_.resize(size_t(n) * 3);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 4096), [&](const tbb::blocked_range<uint32_t>& r) {
    for (uint32_t t = r.begin(); t < r.end(); ++t) {
      const size_t c = size_t(t) * 3;
      const Vec3f centroid =
          (positions[triangles[c]] + positions[triangles[c + 1]] + positions[triangles[c + 2]]) / 3.0f;
      build[t] = {{centroid.x, centroid.y, centroid.z}, t};
    }
  });
  if (n == 0) return;
  nodes_.resize(subtreeNodes(n));
  buildNode(0, 0, n, build, positions, triangles);
  order_.resize(n);
  for (uint32_t slot = 0; slot < n; ++slot) order_[slot] = build[slot].triangle;
}

void TriangleBvh::buildNode(uint32_t nodeIndex, uint32_t first, uint32_t count, std::vector<BuildTriangle>& build,
                            const std::vector<Vec3f>& positions, const std::vector<uint32_t>& triangles) {
  Node& node = nodes_[nodeIndex];
  if (count <= kLeafTriangles) {
    // Leaves copy their corners into slot order, so a query reads them contiguously; the
    // bounds of inner nodes are the union of their children's, computed on the way back up.
    Vec3f lo(INFINITY), hi(-INFINITY);
    for (uint32_t slot = first; slot < first + count; ++slot)
      for (size_t j = 0; j < 3; ++j) {
        const Vec3f& p = positions[triangles[size_t(build[slot].triangle) * 3 + j]];
        corners_[size_t(slot) * 3 + j] = p;
        lo = min(lo, p), hi = max(hi, p);
      }
    for (int k = 0; k < 3; ++k) node.lo[k] = lo[k], node.hi[k] = hi[k];
    node.firstOrRight = first;
    node.count = count;
    return;
  }
  float centroidLo[3] = {INFINITY, INFINITY, INFINITY}, centroidHi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t i = first; i < first + count; ++i)
    for (int k = 0; k < 3; ++k)
      centroidLo[k] = std::fmin(centroidLo[k], build[i].centroid[k]),
      centroidHi[k] = std::fmax(centroidHi[k], build[i].centroid[k]);
  const float ex = centroidHi[0] - centroidLo[0], ey = centroidHi[1] - centroidLo[1], ez = centroidHi[2] - centroidLo[2];
  const int axis = ex >= ey && ex >= ez ? 0 : (ey >= ez ? 1 : 2);
  const uint32_t half = count / 2;
  // Ties broken by triangle index, so the split is a function of the input alone.
  std::nth_element(build.begin() + first, build.begin() + first + half, build.begin() + first + count,
                   [axis](const BuildTriangle& s, const BuildTriangle& t) {
                     return s.centroid[axis] < t.centroid[axis] ||
                            (s.centroid[axis] == t.centroid[axis] && s.triangle < t.triangle);
                   });
  const uint32_t left = nodeIndex + 1, right = nodeIndex + 1 + subtreeNodes(half);
  if (count >= kParallelBuildTriangles)
    tbb::parallel_invoke([&] { buildNode(left, first, half, build, positions, triangles); },
                         [&] { buildNode(right, first + half, count - half, build, positions, triangles); });
  else
    buildNode(left, first, half, build, positions, triangles),
        buildNode(right, first + half, count - half, build, positions, triangles);
  for (int k = 0; k < 3; ++k)
    node.lo[k] = std::fmin(nodes_[left].lo[k], nodes_[right].lo[k]),
    node.hi[k] = std::fmax(nodes_[left].hi[k], nodes_[right].hi[k]);
  node.firstOrRight = right;
  node.count = 0;
}

NearestPoint TriangleBvh::nearest(const Vec3d& p) const {
  NearestPoint best;
  if (nodes_.empty()) return best;
  const auto boxDistanceSquared = [&](const Node& n) {
    const double q[3] = {p.x, p.y, p.z};
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = std::max({double(n.lo[k]) - q[k], 0.0, q[k] - double(n.hi[k])});
      d2 += d * d;
    }
    return d2;
  };
  // Median splits keep the depth at ⌈log2(n / kLeafTriangles)⌉ + 1, far below 64 for 32-bit counts.
  std::array<std::pair<uint32_t, double>, 64> stack;
  size_t top = 0;
  stack[top++] = {0, boxDistanceSquared(nodes_[0])};
  while (top > 0) {
    const auto [index, d2] = stack[--top];
    if (d2 >= best.distanceSquared) continue;
    const Node& node = nodes_[index];
    if (node.count > 0) {
      for (uint32_t slot = node.firstOrRight; slot < node.firstOrRight + node.count; ++slot) {
        const size_t c = size_t(slot) * 3;
        const TrianglePoint t =
            closestPointOnTriangle(p, Vec3d(corners_[c]), Vec3d(corners_[c + 1]), Vec3d(corners_[c + 2]));
        const Vec3d d = p - t.point;
        const double td2 = dot(d, d);
        if (td2 < best.distanceSquared) {
          best.distanceSquared = td2;
          best.triangle = order_[slot];
          best.point = t.point;
          best.u = t.u, best.v = t.v, best.w = t.w;
        }
      }
      continue;
    }
    // Nearer child on top of the stack, so it is searched first and prunes the farther one.
    const uint32_t left = index + 1, right = node.firstOrRight;
    const double dl = boxDistanceSquared(nodes_[left]), dr = boxDistanceSquared(nodes_[right]);
    const bool leftFirst = dl <= dr;
    const std::pair<uint32_t, double> nearer = leftFirst ? std::make_pair(left, dl) : std::make_pair(right, dr);
    const std::pair<uint32_t, double> farther = leftFirst ? std::make_pair(right, dr) : std::make_pair(left, dl);
    if (farther.second < best.distanceSquared) stack[top++] = farther;
    if (nearer.second < best.distanceSquared) stack[top++] = nearer;
  }
  return best;
}

std::vector<double> vertexAbsoluteCurvatures(const std::vector<Vec3f>& positions,
                                             const std::vector<uint32_t>& triangles) {
  CurvatureOptions options;
  options.principal = false;  // the discrete integrals are all |κ1| + |κ2| needs
  return estimateCurvature(positions, triangles, options).absPrincipalSum;
}

}  // namespace surface_compare_detail

namespace {

using namespace surface_compare_detail;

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
