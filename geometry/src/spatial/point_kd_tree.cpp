#include "spatial/point_kd_tree.h"

#include <nanoflann.hpp>

#include <array>

namespace geri::detail {

namespace {

// nanoflann's view of the points.
struct PointsAdaptor {
  const std::vector<Vec3f>* points;
  size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(size_t index, size_t axis) const { return (*points)[index][int(axis)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;  // nanoflann computes the bounds itself
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>, PointsAdaptor, 3,
                                                 uint32_t>;

// Leaves of up to this many points: 10 (nanoflann's default) to 20 measured within 5 % of each
// other on clouds of 10^4 to 10^6 points.
constexpr size_t kLeafPoints = 12;

}  // namespace

struct PointKdTree::Index {
  PointsAdaptor adaptor;
  Tree tree;
  explicit Index(const std::vector<Vec3f>* points)
      : adaptor{points}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafPoints)) {}
};

PointKdTree::PointKdTree(std::vector<Vec3f> points)
    : points_(std::move(points)), index_(std::make_unique<Index>(&points_)) {}

PointKdTree::~PointKdTree() = default;

PointKdTree::Neighbour PointKdTree::nearest(const Vec3f& p) const {
  Neighbour n;
  nearest(p, 1, &n);
  return n;
}

size_t PointKdTree::nearest(const Vec3f& p, size_t k, Neighbour* out) const {
  constexpr size_t kMaxOnStack = 64;
  std::array<uint32_t, kMaxOnStack> indicesOnStack;
  std::array<float, kMaxOnStack> distancesOnStack;
  std::vector<uint32_t> indicesOnHeap;
  std::vector<float> distancesOnHeap;
  uint32_t* indices = indicesOnStack.data();
  float* distances = distancesOnStack.data();
  if (k > kMaxOnStack) {
    indicesOnHeap.resize(k);
    distancesOnHeap.resize(k);
    indices = indicesOnHeap.data();
    distances = distancesOnHeap.data();
  }
  nanoflann::KNNResultSet<float, uint32_t, size_t> result(k);
  result.init(indices, distances);
  const float query[3] = {p.x, p.y, p.z};
  index_->tree.findNeighbors(result, query, nanoflann::SearchParams());
  const size_t found = result.size();
  for (size_t i = 0; i < found; ++i) out[i] = {indices[i], distances[i]};
  return found;
}

}  // namespace geri::detail
