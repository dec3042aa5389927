// The shared one-ring adjacency (see vertex_adjacency.h).
#include "mesh/vertex_adjacency.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <utility>
#include <vector>

namespace geri::detail {

namespace {

// Corners by vertex, by a counting sort, so each vertex's corners stay in increasing order.
void sortCorners(VertexAdjacency& a, const uint32_t* cornerVertex, size_t cornerCount, size_t vertexCount) {
  a.cornerStart.assign(vertexCount + 1, 0);
  for (size_t c = 0; c < cornerCount; ++c) ++a.cornerStart[cornerVertex[c] + 1];
  // cornerStart[v + 1] becomes v's start and, as the fill cursor, ends where v + 1 starts.
  uint32_t running = 0;
  for (size_t v = 0; v < vertexCount; ++v) {
    const uint32_t count = a.cornerStart[v + 1];
    a.cornerStart[v + 1] = running;
    running += count;
  }
  a.corners.resize(cornerCount);
  for (size_t c = 0; c < cornerCount; ++c) a.corners[a.cornerStart[cornerVertex[c] + 1]++] = uint32_t(c);
}

// v's neighbours, ascending and unique, into `ring`; nextPrev(corner) gives the next and the
// previous vertex of the corner's face.
template <class NextPrev>
void gatherRing(const VertexAdjacency& a, uint32_t v, NextPrev nextPrev, std::vector<uint32_t>& ring) {
  ring.clear();
  for (uint32_t i = a.cornerStart[v]; i < a.cornerStart[v + 1]; ++i) {
    const std::pair<uint32_t, uint32_t> np = nextPrev(a.corners[i]);
    if (np.first == v || np.second == v || np.first == np.second) continue;
    ring.push_back(np.first);
    ring.push_back(np.second);
  }
  if (ring.size() > 32) {
    std::sort(ring.begin(), ring.end());
  } else {
    // Insertion sort: usually a dozen entries.
    for (size_t i = 1; i < ring.size(); ++i)
      for (size_t j = i; j > 0 && ring[j] < ring[j - 1]; --j) std::swap(ring[j], ring[j - 1]);
  }
  ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
}

// Two parallel passes over the vertices: ring sizes, then the rings into their rows.
template <class NextPrev>
void buildNeighbours(VertexAdjacency& a, size_t vertexCount, NextPrev nextPrev) {
  a.neighbourStart.resize(vertexCount + 1);
  a.neighbourStart[0] = 0;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, 2048), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<uint32_t> ring;
    for (size_t v = r.begin(); v < r.end(); ++v) {
      gatherRing(a, uint32_t(v), nextPrev, ring);
      a.neighbourStart[v + 1] = uint32_t(ring.size());
    }
  });
  for (size_t v = 0; v < vertexCount; ++v) a.neighbourStart[v + 1] += a.neighbourStart[v];
  a.neighbours.resize(a.neighbourStart[vertexCount]);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertexCount, 2048), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<uint32_t> ring;
    for (size_t v = r.begin(); v < r.end(); ++v) {
      gatherRing(a, uint32_t(v), nextPrev, ring);
      std::copy(ring.begin(), ring.end(), a.neighbours.begin() + a.neighbourStart[v]);
    }
  });
}

}  // namespace

VertexAdjacency triangleAdjacency(const uint32_t* triangles, size_t triangleCount, size_t vertexCount) {
  VertexAdjacency a;
  sortCorners(a, triangles, 3 * triangleCount, vertexCount);
  buildNeighbours(a, vertexCount, [triangles](uint32_t c) {
    const uint32_t t = c / 3, j = c % 3;
    return std::make_pair(triangles[3 * t + (j + 1) % 3], triangles[3 * t + (j + 2) % 3]);
  });
  return a;
}

VertexAdjacency polygonAdjacency(const PolygonMesh& mesh, AdjacencyRows rows) {
  VertexAdjacency a;
  const size_t cornerCount = mesh.faceIndices.size(), vertexCount = mesh.positions.size();
  sortCorners(a, mesh.faceIndices.data(), cornerCount, vertexCount);
  if (rows == AdjacencyRows::Corners) return a;
  // Each corner's next and previous vertex in its face: a corner index alone does not say
  // where its face starts.
  std::vector<std::pair<uint32_t, uint32_t>> nextPrev(cornerCount);
  size_t corner = 0;
  for (uint32_t size : mesh.faceSizes) {
    for (uint32_t i = 0; i < size; ++i)
      nextPrev[corner + i] = {mesh.faceIndices[corner + (i + 1) % size], mesh.faceIndices[corner + (i + size - 1) % size]};
    corner += size;
  }
  buildNeighbours(a, vertexCount, [&nextPrev](uint32_t c) { return nextPrev[c]; });
  return a;
}

}  // namespace geri::detail
