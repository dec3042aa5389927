// The shared one-ring adjacency (geometry/src/mesh/vertex_adjacency.h) on fixtures built here:
// two triangles by hand, and a mixed quad/triangle grid with a degenerate face, against rows
// found by brute force (every corner of the index list; neighbours collected in a std::set).
#include "mesh/vertex_adjacency.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

namespace {

using geri::PolygonMesh;
using geri::Vec3f;
namespace detail = geri::detail;

std::vector<uint32_t> row(const uint32_t* begin, const uint32_t* end) { return {begin, end}; }

// A w × h grid of quads, every third one split into two triangles, plus one triangle with a
// repeated vertex at the end; the vertex order shuffled so rows are not trivially sequential.
PolygonMesh mixedGrid(uint32_t w, uint32_t h) {
  PolygonMesh m;
  const uint32_t n = (w + 1) * (h + 1);
  std::vector<uint32_t> relabel(n);
  for (uint32_t i = 0; i < n; ++i) relabel[i] = i;
  std::shuffle(relabel.begin(), relabel.end(), std::mt19937(7));
  m.positions.assign(n, Vec3f(0.0f));
  auto at = [&](uint32_t x, uint32_t y) { return relabel[y * (w + 1) + x]; };
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const uint32_t a = at(x, y), b = at(x + 1, y), c = at(x + 1, y + 1), d = at(x, y + 1);
      if ((x + y) % 3 == 0) {
        m.faceSizes.insert(m.faceSizes.end(), {3, 3});
        m.faceIndices.insert(m.faceIndices.end(), {a, b, c, a, c, d});
      } else {
        m.faceSizes.push_back(4);
        m.faceIndices.insert(m.faceIndices.end(), {a, b, c, d});
      }
    }
  m.faceSizes.push_back(3);
  m.faceIndices.insert(m.faceIndices.end(), {at(0, 0), at(w, h), at(w, h)});
  return m;
}

}  // namespace

TEST_SUITE("mesh_ops") {
  TEST_CASE("vertex adjacency: two triangles by hand") {
    const std::vector<uint32_t> triangles = {0, 1, 2, 2, 1, 3};
    const detail::VertexAdjacency a = detail::triangleAdjacency(triangles.data(), 2, 5);
    REQUIRE(a.vertexCount() == 5);
    CHECK(row(a.cornersBegin(1), a.cornersEnd(1)) == std::vector<uint32_t>{1, 4});
    CHECK(row(a.cornersBegin(3), a.cornersEnd(3)) == std::vector<uint32_t>{5});
    CHECK(row(a.neighboursBegin(0), a.neighboursEnd(0)) == std::vector<uint32_t>{1, 2});
    CHECK(row(a.neighboursBegin(1), a.neighboursEnd(1)) == std::vector<uint32_t>{0, 2, 3});
    CHECK(row(a.neighboursBegin(2), a.neighboursEnd(2)) == std::vector<uint32_t>{0, 1, 3});
    CHECK(a.neighbourCount(4) == 0);  // isolated: empty rows
    CHECK(a.cornersBegin(4) == a.cornersEnd(4));
  }

  TEST_CASE("vertex adjacency: rows of a mixed polygon mesh match brute force") {
    const PolygonMesh m = mixedGrid(9, 7);
    const detail::VertexAdjacency a = detail::polygonAdjacency(m, detail::AdjacencyRows::CornersAndNeighbours);
    const uint32_t n = uint32_t(m.positions.size());
    REQUIRE(a.vertexCount() == n);
    std::vector<std::vector<uint32_t>> corners(n);
    std::vector<std::set<uint32_t>> neighbours(n);
    size_t start = 0;
    for (uint32_t size : m.faceSizes) {
      for (uint32_t i = 0; i < size; ++i) corners[m.faceIndices[start + i]].push_back(uint32_t(start + i));
      std::set<uint32_t> distinct(m.faceIndices.begin() + long(start), m.faceIndices.begin() + long(start + size));
      if (distinct.size() == size)  // the degenerate face adds no neighbours
        for (uint32_t i = 0; i < size; ++i) {
          const uint32_t v = m.faceIndices[start + i];
          neighbours[v].insert(m.faceIndices[start + (i + 1) % size]);
          neighbours[v].insert(m.faceIndices[start + (i + size - 1) % size]);
        }
      start += size;
    }
    for (uint32_t v = 0; v < n; ++v) {
      CHECK(row(a.cornersBegin(v), a.cornersEnd(v)) == corners[v]);
      CHECK(row(a.neighboursBegin(v), a.neighboursEnd(v)) == std::vector<uint32_t>(neighbours[v].begin(), neighbours[v].end()));
    }
    // Grid vertex (0, 0) is in the split quad (a, b, c), (a, c, d) and in the degenerate
    // triangle, which adds nothing: its neighbours are b, c and d.
    const uint32_t* f = m.faceIndices.data();
    std::vector<uint32_t> expected = {f[1], f[2], f[5]};
    std::sort(expected.begin(), expected.end());
    CHECK(row(a.neighboursBegin(f[0]), a.neighboursEnd(f[0])) == expected);

    const detail::VertexAdjacency cornersOnly = detail::polygonAdjacency(m, detail::AdjacencyRows::Corners);
    CHECK(cornersOnly.neighbours.empty());
    CHECK(cornersOnly.neighbourStart.empty());
    CHECK(std::vector<uint32_t>(cornersOnly.corners.begin(), cornersOnly.corners.end()) ==
          std::vector<uint32_t>(a.corners.begin(), a.corners.end()));
  }

  TEST_CASE("vertex adjacency: triangles and the same triangles as polygons agree") {
    PolygonMesh m = mixedGrid(6, 5);
    // Keep only the triangles.
    PolygonMesh t;
    t.positions = m.positions;
    size_t start = 0;
    for (uint32_t size : m.faceSizes) {
      if (size == 3) {
        t.faceSizes.push_back(3);
        t.faceIndices.insert(t.faceIndices.end(), m.faceIndices.begin() + long(start), m.faceIndices.begin() + long(start + 3));
      }
      start += size;
    }
    const detail::VertexAdjacency p = detail::polygonAdjacency(t, detail::AdjacencyRows::CornersAndNeighbours);
    const detail::VertexAdjacency q = detail::triangleAdjacency(t.faceIndices.data(), t.faceSizes.size(), t.positions.size());
    CHECK(std::vector<uint32_t>(p.cornerStart.begin(), p.cornerStart.end()) == std::vector<uint32_t>(q.cornerStart.begin(), q.cornerStart.end()));
    CHECK(std::vector<uint32_t>(p.corners.begin(), p.corners.end()) == std::vector<uint32_t>(q.corners.begin(), q.corners.end()));
    CHECK(std::vector<uint32_t>(p.neighbourStart.begin(), p.neighbourStart.end()) ==
          std::vector<uint32_t>(q.neighbourStart.begin(), q.neighbourStart.end()));
    CHECK(std::vector<uint32_t>(p.neighbours.begin(), p.neighbours.end()) == std::vector<uint32_t>(q.neighbours.begin(), q.neighbours.end()));
    CHECK(!q.neighbours.empty());
  }
}
