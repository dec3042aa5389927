// reconstruct(): shrink wrapping (Kobbelt, Vorsatz, Labsik & Seidel 1999, "A shrink wrapping
// approach to remeshing polygonal surfaces"), with a point cloud where the paper has a mesh.
//
//   1. The bounding cube of the cloud (a margin of kCubeMargin around its bounding box),
//      subdivided by the chosen scheme to kStartLevel with its 12 edges as infinitely sharp
//      creases, so it is still exactly the cube, only finer.
//   2. At each level, until it settles: every vertex moves by mu·(x − v) toward its nearest
//      cloud point x (a k-d tree query), and by lambda·L_t(v), the umbrella operator
//      L(v) = mean(neighbours) − v without its part along the vertex normal, which spreads
//      the vertices over the surface without pulling them off it. All vertices move at once
//      (Jacobi), so the result does not depend on the thread count.
//   3. Coarse to fine, as the paper does: subdivide() one more level (without creases: the
//      wrapped mesh is smooth) and settle again, up to the levels asked for, or while the mean
//      edge is longer than √2 × the resolution.
//   4. simplify() to the target face count, if one is given.
//
// Outliers: a point whose distance to its kOutlierNeighbours-th nearest neighbour is more than
// kOutlierRatio times the median of the same distance over those neighbours stands apart from
// whatever surface is near it (a local test, so a sparsely sampled region, whose points all
// have far neighbours, is not taken for outliers), and so does one whose distance is more than
// kOutlierGlobalRatio times the median over the cloud. Points kept that lie off the surface pull
// the vertices near them out into tents: the attraction takes every vertex to its nearest
// point, and the relaxation is tangential; shared claims (kSharedClaims) keep the tent's faces
// from collapsing onto the point.
#include "geri/geometry/reconstruct.h"

#include "geri/core/error.h"
#include "geri/geometry/mesh_ops.h"
#include "geri/geometry/simplify.h"

#include "mesh/vertex_adjacency.h"
#include "spatial/point_kd_tree.h"
#include "spatial/triangle_bvh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>  // parallel_deterministic_reduce: the same sums on any thread count

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

namespace geri {

namespace {

using detail::PointKdTree;

// The cube's half size is that of the bounding box's longest side times (1 + kCubeMargin).
constexpr double kCubeMargin = 0.1;
// The level the cube is first wrapped at (or the levels asked for, if fewer): coarse enough
// that a few iterations bring it onto the cloud, fine enough not to cut off a part of it.
constexpr int kStartLevel = 2;
constexpr int kMaxLevels = 8;
constexpr size_t kOutlierNeighbours = 8;
constexpr double kOutlierRatio = 2.0;
// ... or more than kOutlierGlobalRatio times the median of that distance over the whole cloud:
// a few outliers together far from the surface are each other's neighbours, and the local
// test alone keeps them. A region sampled up to kOutlierGlobalRatio² times more sparsely than
// the median is still kept.
constexpr double kOutlierGlobalRatio = 5.0;
// A cloud point that is the nearest of more than kSharedClaims vertices pulls each of them with
// kSharedClaims / (their number) of the attraction: far from the surface (an outlier kept, a
// gap in the sampling) a whole patch of vertices would otherwise shrink onto one point into
// faces of zero area. With about as many vertices as points, a point is rarely the nearest of
// more than two or three.
constexpr uint32_t kSharedClaims = 4;
// Sharpness of an infinitely sharp crease in OpenSubdiv.
constexpr float kSharpCrease = 10.0f;

[[noreturn]] void fail(const std::string& source, const std::string& element, const std::string& problem) {
  throw InputError(SourceLocation{source, 0, 0, element}, problem);
}

void checkOptions(const ReconstructOptions& o, const std::string& source) {
  if (o.scheme != SubdivisionScheme::CatmullClark && o.scheme != SubdivisionScheme::Loop)
    fail(source, "scheme", "reconstruct subdivides by catmull-clark or loop only");
  if (o.levels != 0 && (o.levels < 1 || o.levels > kMaxLevels))
    fail(source, "levels", "levels must lie in 1..8, got " + std::to_string(o.levels));
  if (!std::isnan(o.resolution) && !(o.resolution > 0 && std::isfinite(o.resolution)))
    fail(source, "resolution", "resolution must be a finite length > 0");
  if (o.levels != 0 && !std::isnan(o.resolution)) fail(source, "resolution", "give levels or resolution, not both");
  if (!(o.mu > 0 && o.mu <= 1)) fail(source, "mu", "mu must lie in (0, 1]");
  if (!(o.lambda >= 0 && o.lambda <= 1)) fail(source, "lambda", "lambda must lie in [0, 1]");
  if (!(o.tolerance > 0 && o.tolerance <= 1)) fail(source, "tolerance", "tolerance must lie in (0, 1]");
  if (o.maxIterations < 1 || o.maxIterations > 100000)
    fail(source, "max_iterations", "max_iterations must lie in 1..100000");
}

// The points kept (outliers dropped, if asked) and their mean nearest-neighbour distance.
struct CleanCloud {
  std::vector<Vec3f> points;
  size_t outliers = 0;
  double spacing = 0;
};

CleanCloud cleanCloud(const std::vector<Vec3f>& positions, bool removeOutliers) {
  const size_t n = positions.size();
  const PointKdTree tree(positions);
  // Each point's nearest neighbour distance and distance to its k-th neighbour (the query's
  // first answer is the point itself, or a duplicate of it).
  const size_t k = std::min(kOutlierNeighbours, n - 1);
  std::vector<float> nearestDistance(n), kthDistance(n);
  std::vector<uint32_t> neighbours(n * k);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& r) {
    std::array<PointKdTree::Neighbour, kOutlierNeighbours + 1> found;
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const size_t got = tree.nearest(positions[i], k + 1, found.data());
      nearestDistance[i] = std::sqrt(found[std::min<size_t>(1, got - 1)].distanceSquared);
      kthDistance[i] = std::sqrt(found[got - 1].distanceSquared);
      for (size_t j = 0; j < k; ++j) neighbours[i * k + j] = found[std::min(j + 1, got - 1)].index;
    }
  });
  std::vector<char> outlier(n, 0);
  std::vector<float> sorted = kthDistance;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  const float globalLimit = float(kOutlierGlobalRatio) * sorted[n / 2];
  if (removeOutliers && k > 0)
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& r) {
      std::array<float, kOutlierNeighbours> around;
      for (size_t i = r.begin(); i < r.end(); ++i) {
        for (size_t j = 0; j < k; ++j) around[j] = kthDistance[neighbours[i * k + j]];
        std::nth_element(around.begin(), around.begin() + k / 2, around.begin() + k);
        outlier[i] = kthDistance[i] > kOutlierRatio * around[k / 2] || kthDistance[i] > globalLimit;
      }
    });
  CleanCloud clean;
  clean.points.reserve(n);
  double spacingSum = 0;
  for (size_t i = 0; i < n; ++i) {
    if (outlier[i]) {
      ++clean.outliers;
      continue;
    }
    clean.points.push_back(positions[i]);
    spacingSum += nearestDistance[i];
  }
  clean.spacing = clean.points.empty() ? 0 : spacingSum / double(clean.points.size());
  return clean;
}

// The cube centred on `centre` with half side `half`, facing outwards, and its 12 edges as sharp
// creases: six quads, or for Loop each quad cut into four triangles about its centre. (Two
// triangles per quad leave corners of valence 3 and 4, whose triangles the umbrella operator
// stretches to about twice the mean edge; four keep every corner at the regular valence 6.)
PolygonMesh boundingCube(const Vec3f& centre, float half, bool triangles, std::vector<Crease>& creases) {
  PolygonMesh cube;
  for (int i = 0; i < 8; ++i)
    cube.positions.push_back(centre + half * Vec3f(i & 1 ? 1.0f : -1.0f, i & 2 ? 1.0f : -1.0f, i & 4 ? 1.0f : -1.0f));
  // Counter-clockwise seen from outside.
  const uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    if (triangles) {
      const auto middle = uint32_t(cube.positions.size());
      cube.positions.push_back(0.25f * (cube.positions[q[0]] + cube.positions[q[1]] + cube.positions[q[2]] +
                                        cube.positions[q[3]]));
      for (int k = 0; k < 4; ++k) {
        cube.faceSizes.push_back(3);
        cube.faceIndices.insert(cube.faceIndices.end(), {q[k], q[(k + 1) % 4], middle});
      }
    } else {
      cube.faceSizes.push_back(4);
      cube.faceIndices.insert(cube.faceIndices.end(), {q[0], q[1], q[2], q[3]});
    }
  }
  creases.clear();
  for (uint32_t a = 0; a < 8; ++a)
    for (uint32_t bit : {1u, 2u, 4u})
      if (!(a & bit)) creases.push_back({a, a | bit, kSharpCrease});
  return cube;
}

struct WrapResult {
  int iterations = 0;
  bool settled = false;
};

// Attraction and tangential relaxation on `mesh` (its topology fixed) until the RMS move of an
// iteration is below `settledMove`, or maxIterations.
WrapResult wrap(PolygonMesh& mesh, const PointKdTree& tree, const ReconstructOptions& options, double settledMove) {
  const detail::VertexAdjacency rings = detail::polygonAdjacency(mesh, detail::AdjacencyRows::CornersAndNeighbours);
  const size_t n = mesh.positions.size();
  std::vector<Vec3f> next(n);
  std::vector<uint32_t> nearest(n), claims(tree.size(), 0);
  WrapResult result;
  const float mu = float(options.mu), lambda = float(options.lambda);
  while (result.iterations < options.maxIterations) {
    computeVertexNormals(mesh);
    const std::vector<Vec3f>& normals = mesh.normals.values;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 512), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t v = r.begin(); v < r.end(); ++v) nearest[v] = tree.nearest(mesh.positions[v]).index;
    });
    for (uint32_t i : nearest) ++claims[i];
    const double squaredMoves = tbb::parallel_deterministic_reduce(
        tbb::blocked_range<size_t>(0, n, 512), 0.0,
        [&](const tbb::blocked_range<size_t>& r, double sum) {
          for (size_t v = r.begin(); v < r.end(); ++v) {
            const Vec3f p = mesh.positions[v];
            // A point that is the nearest of many vertices shares its pull among them (see
            // kSharedClaims), so they cannot all collapse onto it.
            const uint32_t claimed = claims[nearest[v]];
            const float share = claimed > kSharedClaims ? float(kSharedClaims) / float(claimed) : 1.0f;
            const Vec3f attraction = share * (tree.points()[nearest[v]] - p);
            Vec3f centroid(0.0f);
            const uint32_t first = rings.neighbourStart[v], last = rings.neighbourStart[v + 1];
            for (uint32_t i = first; i < last; ++i) centroid += mesh.positions[rings.neighbours[i]];
            const Vec3f umbrella = last > first ? centroid / float(last - first) - p : Vec3f(0.0f);
            const Vec3f tangential = umbrella - dot(umbrella, normals[v]) * normals[v];
            const Vec3f move = mu * attraction + lambda * tangential;
            next[v] = p + move;
            sum += double(dot(move, move));
          }
          return sum;
        },
        std::plus<double>());
    for (uint32_t i : nearest) claims[i] = 0;
    mesh.positions.swap(next);
    ++result.iterations;
    if (std::sqrt(squaredMoves / double(n)) < settledMove) {
      result.settled = true;
      break;
    }
  }
  mesh.normals.clear();
  return result;
}

double meanEdgeLength(const PolygonMesh& mesh) {
  double sum = 0;
  size_t count = 0, corner = 0;
  for (uint32_t size : mesh.faceSizes) {
    for (uint32_t i = 0; i < size; ++i)
      sum += length(mesh.positions[mesh.faceIndices[corner + (i + 1) % size]] - mesh.positions[mesh.faceIndices[corner + i]]);
    count += size;
    corner += size;
  }
  return count ? sum / double(count) : 0;  // every interior edge counted twice, so still the mean
}

PolygonMesh triangulated(const PolygonMesh& mesh) {
  bool allTriangles = true;
  for (uint32_t size : mesh.faceSizes) allTriangles &= size == 3;
  if (allTriangles) return mesh;
  const TriangleMesh t = toTriangleMesh(mesh);  // no attributes: vertices stay as they are
  PolygonMesh out;
  out.positions = t.positions;
  out.faceSizes.assign(t.triangleCount(), 3);
  out.faceIndices = t.triangles;
  return out;
}

// The result's distances to the cloud, into `stats`.
void measure(const PolygonMesh& mesh, const PointKdTree& tree, ReconstructStats& stats) {
  using detail::TriangleBvh;
  using detail::Vec3d;
  const PolygonMesh triangles = triangulated(mesh);
  const TriangleBvh bvh(triangles.positions, triangles.faceIndices);
  const std::vector<Vec3f>& points = tree.points();
  using MaxAndSum = std::pair<double, double>;
  const auto combine = [](MaxAndSum a, MaxAndSum b) { return MaxAndSum{std::max(a.first, b.first), a.second + b.second}; };
  const MaxAndSum toSurface = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<size_t>(0, points.size(), 1024), MaxAndSum{0, 0},
      [&](const tbb::blocked_range<size_t>& r, MaxAndSum acc) {
        for (size_t i = r.begin(); i < r.end(); ++i) {
          const double d2 = bvh.nearest(Vec3d(points[i])).distanceSquared;
          acc = {std::max(acc.first, d2), acc.second + d2};
        }
        return acc;
      },
      combine);
  const MaxAndSum toCloud = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<size_t>(0, mesh.positions.size(), 1024), MaxAndSum{0, 0},
      [&](const tbb::blocked_range<size_t>& r, MaxAndSum acc) {
        for (size_t v = r.begin(); v < r.end(); ++v) {
          const double d2 = tree.nearest(mesh.positions[v]).distanceSquared;
          acc = {std::max(acc.first, d2), acc.second + d2};
        }
        return acc;
      },
      combine);
  stats.cloudToSurfaceMax = std::sqrt(toSurface.first);
  stats.cloudToSurfaceRms = std::sqrt(toSurface.second / double(points.size()));
  stats.vertexToCloudMax = std::sqrt(toCloud.first);
  stats.vertexToCloudRms = std::sqrt(toCloud.second / double(std::max<size_t>(1, mesh.positions.size())));
}

}  // namespace

std::string ReconstructStats::summary() const {
  char text[400];
  std::snprintf(text, sizeof text,
                "cloud to surface max %.4g, RMS %.4g; vertices to cloud max %.4g, RMS %.4g (diagonal %.4g); "
                "%d levels, mean edge %.3g (point spacing %.3g), %d iterations, %s; %zu of %zu points dropped as outliers",
                cloudToSurfaceMax, cloudToSurfaceRms, vertexToCloudMax, vertexToCloudRms, diagonal, levels, meanEdge,
                spacing, iterations, settled ? "settled" : "not settled", outliers, points);
  return text;
}

PolygonMesh reconstruct(const PointCloud& cloud, const ReconstructOptions& options, const std::string& source,
                        ReconstructStats* statsOut) {
  checkOptions(options, source);
  if (cloud.size() < kMinReconstructPoints)
    fail(source, "points", std::to_string(cloud.size()) + (cloud.size() == 1 ? " point" : " points") +
                               "; reconstruction needs at least " + std::to_string(kMinReconstructPoints));
  for (size_t i = 0; i < cloud.size(); ++i)
    if (!isFinite(cloud.positions[i])) fail(source, "point " + std::to_string(i), "coordinate is NaN or infinite");

  ReconstructStats stats;
  stats.points = cloud.size();
  CleanCloud clean = cleanCloud(cloud.positions, options.removeOutliers);
  if (clean.points.size() < kMinReconstructPoints)
    fail(source, "points", std::to_string(clean.points.size()) + " points are left after dropping " +
                               std::to_string(clean.outliers) + " outliers; reconstruction needs at least " +
                               std::to_string(kMinReconstructPoints));
  stats.outliers = clean.outliers;
  stats.spacing = clean.spacing;
  Vec3f lo(INFINITY), hi(-INFINITY);
  for (const Vec3f& p : clean.points) lo = min(lo, p), hi = max(hi, p);
  const float extent = maxComponent(hi - lo);
  stats.diagonal = length(hi - lo);
  if (!(extent > 0))
    fail(source, "points", "all " + std::to_string(clean.points.size()) +
                               " points coincide; expected a cloud with a bounding box of non-zero size");
  const PointKdTree tree(std::move(clean.points));

  const bool loop = options.scheme == SubdivisionScheme::Loop;
  const double resolution = options.levels > 0          ? NAN
                            : !std::isnan(options.resolution) ? options.resolution
                                                              : kDefaultResolutionSpacings * stats.spacing;
  const int startLevel = options.levels > 0 ? std::min(options.levels, kStartLevel) : kStartLevel;
  const double settledMove = options.tolerance * stats.diagonal;

  SubdivideOptions refine;
  refine.scheme = options.scheme;
  refine.levels = startLevel;
  PolygonMesh mesh = boundingCube(0.5f * (lo + hi), float(0.5 * extent * (1 + kCubeMargin)), loop, refine.creases);
  mesh = subdivide(mesh, refine, source);
  refine.creases.clear();
  refine.levels = 1;
  for (int level = startLevel;; ++level) {
    const WrapResult w = wrap(mesh, tree, options, settledMove);
    stats.iterations += w.iterations;
    stats.settled = w.settled;
    stats.levels = level;
    stats.meanEdge = meanEdgeLength(mesh);
    const bool more = options.levels > 0 ? level < options.levels
                                         : level < kMaxLevels && stats.meanEdge > std::sqrt(2.0) * resolution;
    if (!more) break;
    mesh = subdivide(mesh, refine, source);
  }
  stats.facesWrapped = mesh.faceCount();

  if (options.targetFaces > 0 && options.targetFaces < mesh.faceCount()) {
    SimplifyOptions simplifyOptions;
    simplifyOptions.targetFaces = options.targetFaces;
    mesh = simplify(triangulated(mesh), simplifyOptions, source);
  }
  measure(mesh, tree, stats);
  if (statsOut) *statsOut = stats;
  return mesh;
}

}  // namespace geri
