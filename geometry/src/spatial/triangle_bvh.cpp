// The triangle BVH for nearest-point queries (see triangle_bvh.h).
#include "spatial/triangle_bvh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace geri::detail {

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

}  // namespace geri::detail
