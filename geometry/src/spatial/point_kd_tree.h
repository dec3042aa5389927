// Nearest-neighbour queries over a fixed point set through a k-d tree (Friedman, Bentley &
// Finkel 1977, "An algorithm for finding best matches in logarithmic expected time"), built by
// nanoflann, whose header stays in point_kd_tree.cpp. Private to geri_geometry (and its tests
// and benchmarks).
#pragma once

#include "geri/core/vec.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace geri::detail {

class PointKdTree {
 public:
  struct Neighbour {
    uint32_t index = 0;           // into the points the tree was built from
    float distanceSquared = 0;
  };

  // Builds the tree over a copy of `points` (at least one).
  explicit PointKdTree(std::vector<Vec3f> points);
  ~PointKdTree();
  PointKdTree(const PointKdTree&) = delete;
  PointKdTree& operator=(const PointKdTree&) = delete;

  // The point nearest to p. Safe to call from several threads at once.
  Neighbour nearest(const Vec3f& p) const;
  // The k nearest points to p, nearest first, into out[0 .. returned count) (fewer than k only
  // when the set is smaller). Safe to call from several threads at once.
  size_t nearest(const Vec3f& p, size_t k, Neighbour* out) const;

  const std::vector<Vec3f>& points() const { return points_; }
  size_t size() const { return points_.size(); }

 private:
  struct Index;
  std::vector<Vec3f> points_;
  std::unique_ptr<Index> index_;
};

}  // namespace geri::detail
