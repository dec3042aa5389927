// Nearest-point queries over a triangle soup through an AABB tree: the spatial index that
// surface comparison (Metro's sample-to-surface distances) and reconstruction (projection of
// the simplified mesh back onto the dense one) share. Private to geri_geometry.
#pragma once

#include "common/point_triangle_distance.h"
#include "common/vec3d.h"

#include "geri/core/vec.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace geri::detail {

struct NearestPoint {
  uint32_t triangle = 0;  // index into the triangles the BVH was built from
  double distanceSquared = INFINITY;
  Vec3d point;
  double u = 1, v = 0, w = 0;  // barycentric coordinates in that triangle
};

// Built top-down, each node split at the median centroid along the longest axis of its
// centroids' bounds, at most `kLeafTriangles` triangles per leaf. The tree's shape depends only
// on the input, never on the thread count (subtree sizes are known before building, so halves
// are built in parallel into fixed slots).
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

}  // namespace geri::detail
