// Surface reconstruction from a point cloud by shrink wrapping (Kobbelt, Vorsatz, Labsik &
// Seidel 1999, "A shrink wrapping approach to remeshing polygonal surfaces"): a subdivided
// bounding cube is pulled onto the cloud, coarse to fine, then simplified.
#pragma once

#include "geri/geometry/mesh.h"
#include "geri/geometry/point_cloud.h"
#include "geri/geometry/subdivide.h"

#include <cmath>
#include <cstddef>
#include <string>

namespace geri {

struct ReconstructOptions {
  // How the cube is refined, through subdivide(): CatmullClark (quads) or Loop (triangles).
  SubdivisionScheme scheme = SubdivisionScheme::Loop;
  // The resolution, at most one of the two: `levels` subdivision levels of the cube (1..8), or
  // `resolution`, the mean edge length aimed at (scene units; levels are added while the
  // wrapped mesh's mean edge is longer than √2 × resolution, up to 8). Neither: resolution =
  // kDefaultResolutionSpacings × the cloud's mean nearest-neighbour spacing.
  int levels = 0;
  double resolution = NAN;
  // v ← v + mu·(x − v) + lambda·L_t(v): x the nearest cloud point, L_t the tangential part of
  // the umbrella operator. 0 < mu ≤ 1, 0 ≤ lambda ≤ 1. A smaller lambda keeps vertices nearer
  // their points (a closer surface), a larger one spreads them into rounder triangles: on the
  // test shapes lambda 0.2 / 0.3 / 0.5 gave Hausdorff distances of about 0.4 / 0.6 / 1.2 % of
  // the size and least triangle qualities of about 0.001 / 0.05 / 0.03–0.25.
  double mu = 0.5;
  double lambda = 0.3;
  // A level has settled when the root mean square of one iteration's vertex moves falls below
  // tolerance × the cloud's bounding-box diagonal; at most maxIterations iterations per level.
  double tolerance = 1e-4;
  int maxIterations = 200;
  // The final simplification (simplify(), QEM) to this many faces; 0: none.
  size_t targetFaces = 0;
  // Drop isolated points before wrapping (see reconstruct.cpp: a point whose distance to its
  // 8th nearest neighbour is more than twice the median of that distance among those
  // neighbours, or more than five times its median over the cloud).
  bool removeOutliers = true;
};

// Mesh edges of kDefaultResolutionSpacings mean point spacings: a vertex then has a few points
// to settle on, and a cloud's noise averages out between them.
constexpr double kDefaultResolutionSpacings = 2.0;

// The fewest points reconstruct() accepts (after outlier removal).
constexpr size_t kMinReconstructPoints = 16;

struct ReconstructStats {
  size_t points = 0;       // in the cloud
  size_t outliers = 0;     // dropped before wrapping
  double spacing = 0;      // mean nearest-neighbour distance of the points kept
  double diagonal = 0;     // bounding-box diagonal of the points kept
  int levels = 0;          // subdivision levels of the cube
  double meanEdge = 0;     // of the wrapped mesh, before simplification
  int iterations = 0;      // over all levels
  bool settled = false;    // the last level settled within maxIterations
  size_t facesWrapped = 0; // before simplification
  // Distances (scene units) of the result: from each point kept to the surface (exact nearest
  // point on the triangles), and from each vertex to its nearest point.
  double cloudToSurfaceMax = 0, cloudToSurfaceRms = 0;
  double vertexToCloudMax = 0, vertexToCloudRms = 0;

  // One line: levels, iterations, settling, outliers and the distances.
  std::string summary() const;
};

// Reconstructs a closed genus-0 surface from `cloud`. The result is closed and manifold by
// construction (a deformed cube); how well it follows the cloud depends on the shape: deep
// concavities and holes (genus > 0) are bridged, not followed. Throws InputError naming `source`
// for fewer than kMinReconstructPoints points, non-finite coordinates, all points coincident, or
// options out of range.
PolygonMesh reconstruct(const PointCloud& cloud, const ReconstructOptions& options, const std::string& source,
                        ReconstructStats* stats = nullptr);

}  // namespace geri
