// Surface reconstruction from a point cloud by shrink wrapping (Kobbelt, Vorsatz, Labsik &
// Seidel 1999, "A shrink wrapping approach to remeshing polygonal surfaces"): a subdivided
// bounding cube is pulled onto the cloud, coarse to fine, then simplified.
#pragma once

#include "geri/geometry/mesh.h"
#include "geri/geometry/op_options.h"
#include "geri/geometry/point_cloud.h"
#include "geri/geometry/subdivide.h"

#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>

namespace geri {

struct ReconstructOptions {
  // How the cube is refined, through subdivide(): CatmullClark (quads) or Loop (triangles).
  SubdivisionScheme scheme = SubdivisionScheme::Loop;
  // The resolution, at most one of the two: `levels` subdivision levels of the cube, or
  // `resolution`, the mean edge length aimed at (scene units; levels are added while the
  // wrapped mesh's mean edge is longer than √2 × resolution, up to 8). Neither: resolution =
  // kDefaultResolutionSpacings × the cloud's mean nearest-neighbour spacing.
  int levels = 0;
  double resolution = NAN;
  // v ← v + mu·(x − v) + lambda·L_t(v): x the nearest cloud point, L_t the tangential part of
  // the umbrella operator. A smaller lambda keeps vertices nearer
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

// The options' one declaration (op_options.h); reconstruct() accepts exactly these ranges (0
// levels and NaN resolution: not given).
template <class Options, class Visit>
std::enable_if_t<std::is_same_v<std::remove_const_t<Options>, ReconstructOptions>> forEachOption(Options& o, Visit&& visit) {
  static const OpOption scheme =
      OpOption("scheme",
               "how the cube is subdivided: Loop from a cube of 4 triangles per side (triangles), Catmull-Clark from "
               "its 6 quads (quads, triangulated only to simplify)")
          .oneOf({{"catmull-clark", int(SubdivisionScheme::CatmullClark)}, {"loop", int(SubdivisionScheme::Loop)}});
  static const OpOption levels =
      OpOption("levels", "subdivision levels of the cube: Loop gives 24·4^levels faces, Catmull-Clark 6·4^levels")
          .between(1, 8)
          .unsetMeans("from `resolution`");
  static const OpOption resolution =
      OpOption("resolution", "the mean edge length aimed at, in object units (not with `levels`)")
          .above(0)
          .unsetMeans("2 × the mean nearest-neighbour spacing of the points")
          .outOfRange("expected a length > 0 (object units), or leave it out to follow the point spacing");
  static const OpOption mu =
      OpOption("mu", "attraction toward the nearest point, per iteration").between(0, 1).open(true, false);
  static const OpOption lambda =
      OpOption("lambda",
               "tangential relaxation, per iteration: smaller stays closer to the points, larger makes rounder "
               "triangles (on the test shapes 0.2 / 0.3 / 0.5 gave Hausdorff distances of about 0.4 / 0.6 / 1.2 % "
               "of the size)")
          .between(0, 1);
  static const OpOption tolerance =
      OpOption("tolerance",
               "a level has settled when the root mean square of an iteration's vertex moves is below this × the "
               "cloud's bounding-box diagonal")
          .between(0, 1)
          .open(true, false);
  static const OpOption maxIterations =
      OpOption("max_iterations", "iterations per level at most; a level that did not settle is reported so")
          .between(1, 100000);
  static const OpOption targetFaces =
      OpOption("target_faces", "simplify to this many faces; 0 keeps the wrapped mesh").atLeast(0);
  static const OpOption keepOutliers =
      OpOption("keep_outliers", "wrap every point, instead of dropping isolated ones first").clears();
  visit(scheme, o.scheme);
  visit(levels, o.levels);
  visit(resolution, o.resolution);
  visit(mu, o.mu);
  visit(lambda, o.lambda);
  visit(tolerance, o.tolerance);
  visit(maxIterations, o.maxIterations);
  visit(targetFaces, o.targetFaces);
  visit(keepOutliers, o.removeOutliers);
}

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
