// The pieces of compareSurfaces() that tests check on their own: exact point–triangle
// distance, the nearest-point BVH over triangles and the per-vertex discrete curvature.
#pragma once

#include "geri/core/vec.h"

#include "vec3d.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace geri::surface_compare_detail {

using detail::Vec3d;  // vec3d.h, with its functions below
using detail::cross;
using detail::dot;
using detail::length;

// Which feature of the triangle the closest point lies on (Ericson's Voronoi regions).
enum class TriangleRegion { VertexA, VertexB, VertexC, EdgeAB, EdgeBC, EdgeCA, Face };

struct TrianglePoint {
  Vec3d point;
  double u = 1, v = 0, w = 0;  // barycentric: point = u·a + v·b + w·c
  TriangleRegion region = TriangleRegion::VertexA;
};

// The point of triangle abc nearest to p, by Ericson's region tests (Real-Time Collision
// Detection, 2005, §5.1.5). Degenerate triangles give a point of their segment or vertex.
TrianglePoint closestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c);

struct NearestPoint {
  uint32_t triangle = 0;  // index into the triangles the BVH was built from
  double distanceSquared = INFINITY;
  Vec3d point;
  double u = 1, v = 0, w = 0;  // barycentric coordinates in that triangle
};

// An AABB tree over a triangle soup for nearest-point queries: built top-down, each node split
// at the median centroid along the longest axis of its centroids' bounds, at most
// `kLeafTriangles` triangles per leaf. The tree's shape depends only on the input, never on
// the thread count (subtree sizes are known before building, so halves are built in parallel
// into fixed slots).
class TriangleBvh {
 public:
  static constexpr uint32_t kLeafTriangles = 4;

  TriangleBvh(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& triangles);

  // Nearest point over all triangles; ties go to whichever the traversal meets first, which is
  // fixed for a given query.
  NearestPoint nearest(const Vec3d& p) const;

  size_t nodeCount() const { return nodes_.size(); }

 private:
  struct Node {
    float lo[3], hi[3];
    uint32_t firstOrRight;  // leaf: first slot in order_; inner: index of the right child (left is next)
    uint32_t count;         // triangles in a leaf, 0 for an inner node
  };
  struct BuildTriangle {
    float centroid[3];
    uint32_t triangle;
  };
  void buildNode(uint32_t nodeIndex, uint32_t first, uint32_t count, std::vector<BuildTriangle>& build,
                 const std::vector<Vec3f>& positions, const std::vector<uint32_t>& triangles);

  std::vector<Node> nodes_;
  std::vector<uint32_t> order_;   // triangle indices in leaf order
  std::vector<Vec3f> corners_;    // 3 per slot of order_, so a leaf reads contiguous memory
};

// Per-vertex discrete |κ1|+|κ2| of a triangle mesh (the curvature module's absPrincipalSum:
// angle defect and dihedral |H| over mixed Voronoi areas). Vertices without triangles get 0.
std::vector<double> vertexAbsoluteCurvatures(const std::vector<Vec3f>& positions,
                                             const std::vector<uint32_t>& triangles);

}  // namespace geri::surface_compare_detail
