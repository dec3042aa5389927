// The reconstruct op's nearest-neighbour queries through its k-d tree against a linear scan of
// the same points, and the whole op, on a cloud sampled area-uniformly (fixed seed) from a
// mesh: by default the bunny, 100 000 points.
//
// Queries: points near the surface (cloud points moved by up to 2 % of the bounding-box
// diagonal), one thread, the tree's build time counted separately; the scan is a plain loop
// over the points keeping the nearest. Both must find the same distances. Then reconstruct()
// with its defaults (all threads), and the distances it reports.
//
//   build/bin/bench_reconstruct [--mesh FILE] [--points N] [--queries Q]
#include "geri/geometry/mesh_io.h"
#include "geri/geometry/point_cloud.h"
#include "geri/geometry/reconstruct.h"

#include "spatial/point_kd_tree.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace geri;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

struct Random {
  std::mt19937 engine;
  explicit Random(unsigned seed) : engine(seed) {}
  double operator()() { return double(engine() >> 8) * (1.0 / 16777216.0); }
};

// Area-uniform samples of the mesh's faces (fanned into triangles).
std::vector<Vec3f> sampleSurface(const PolygonMesh& mesh, size_t count, Random& random) {
  std::vector<std::array<Vec3f, 3>> triangles;
  std::vector<double> cumulative;
  double total = 0;
  size_t corner = 0;
  for (uint32_t n : mesh.faceSizes) {
    for (uint32_t k = 1; k + 1 < n; ++k) {
      const Vec3f a = mesh.positions[mesh.faceIndices[corner]], b = mesh.positions[mesh.faceIndices[corner + k]],
                  c = mesh.positions[mesh.faceIndices[corner + k + 1]];
      total += 0.5 * length(cross(b - a, c - a));
      triangles.push_back({a, b, c});
      cumulative.push_back(total);
    }
    corner += n;
  }
  std::vector<Vec3f> points;
  for (size_t i = 0; i < count; ++i) {
    const size_t t = std::min(size_t(std::lower_bound(cumulative.begin(), cumulative.end(), random() * total) -
                                     cumulative.begin()),
                              triangles.size() - 1);
    const double r1 = std::sqrt(random()), r2 = random();
    const auto& [a, b, c] = triangles[t];
    points.push_back(float(1 - r1) * a + float(r1 * (1 - r2)) * b + float(r1 * r2) * c);
  }
  return points;
}

}  // namespace

int main(int argc, char** argv) {
  std::string meshPath = GERI_SOURCE_DIR "/tests/data/meshes/bunny.off";
  size_t pointCount = 100000, queryCount = 2000;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--mesh") && i + 1 < argc) meshPath = argv[++i];
    else if (!std::strcmp(argv[i], "--points") && i + 1 < argc) pointCount = size_t(std::max(100, std::atoi(argv[++i])));
    else if (!std::strcmp(argv[i], "--queries") && i + 1 < argc) queryCount = size_t(std::max(1, std::atoi(argv[++i])));
    else {
      std::fprintf(stderr, "usage: %s [--mesh FILE] [--points N] [--queries Q]\n", argv[0]);
      return 2;
    }
  }
  const PolygonMesh mesh = readMesh(meshPath);
  Random random(1);
  PointCloud cloud;
  cloud.positions = sampleSurface(mesh, pointCount, random);
  Vec3f lo(INFINITY), hi(-INFINITY);
  for (const Vec3f& p : cloud.positions) lo = min(lo, p), hi = max(hi, p);
  const float diagonal = length(hi - lo);
  std::vector<Vec3f> queries;
  for (size_t i = 0; i < queryCount; ++i) {
    const Vec3f offset(float(random() - 0.5), float(random() - 0.5), float(random() - 0.5));
    queries.push_back(cloud.positions[size_t(random() * double(pointCount)) % pointCount] + 0.04f * diagonal * offset);
  }

  std::printf("%s: %zu points sampled, %zu queries near the surface, 1 thread\n", meshPath.c_str(), pointCount, queryCount);
  auto t0 = Clock::now();
  const detail::PointKdTree tree(cloud.positions);
  auto t1 = Clock::now();
  const double build = seconds(t0, t1);
  // Repeated until a second has passed, for a stable rate.
  size_t treeQueries = 0;
  double treeSum = 0;
  t0 = Clock::now();
  do {
    for (const Vec3f& q : queries) treeSum += tree.nearest(q).distanceSquared;
    treeQueries += queries.size();
    t1 = Clock::now();
  } while (seconds(t0, t1) < 1.0);
  const double treeRate = double(treeQueries) / seconds(t0, t1);
  double scanSum = 0;
  size_t mismatches = 0;
  t0 = Clock::now();
  for (size_t i = 0; i < queries.size(); ++i) {
    float best = INFINITY;
    for (const Vec3f& p : cloud.positions) {
      const Vec3f d = p - queries[i];
      best = std::min(best, dot(d, d));
    }
    scanSum += best;
    mismatches += best != tree.nearest(queries[i]).distanceSquared;
  }
  t1 = Clock::now();
  const double scanRate = double(queries.size()) / seconds(t0, t1);
  std::printf("k-d tree: built in %.1f ms, %.3g queries/s\n", 1e3 * build, treeRate);
  std::printf("linear scan: %.3g queries/s\n", scanRate);
  std::printf("ratio: the k-d tree answers %.0f times as fast (%zu of %zu distances differ)\n", treeRate / scanRate,
              mismatches, queries.size());
  if (treeSum < 0 || scanSum < 0) return 1;

  ReconstructStats stats;
  t0 = Clock::now();
  const PolygonMesh wrapped = reconstruct(cloud, {}, meshPath, &stats);
  t1 = Clock::now();
  std::printf("reconstruct (defaults): %zu faces in %.2f s; %s\n", wrapped.faceCount(), seconds(t0, t1),
              stats.summary().c_str());
  ReconstructOptions simplified;
  simplified.targetFaces = 20000;
  t0 = Clock::now();
  const PolygonMesh small = reconstruct(cloud, simplified, meshPath, &stats);
  t1 = Clock::now();
  std::printf("reconstruct (target 20000 faces): %zu faces in %.2f s; %s\n", small.faceCount(), seconds(t0, t1),
              stats.summary().c_str());
  return 0;
}
