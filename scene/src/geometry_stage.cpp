#include "geometry_stage.h"

#include "geometry_cache.h"
#include "geometry_ops_pixel_measure.h"
#include "geri/core/error.h"
#include "geri/geometry/mesh_ops.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <utility>

namespace geri::detail {

namespace {

std::string formatSeconds(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f s", seconds);
  return text;
}

// Gives every displacement refined by pixels its measure; returns what the measure reads, for
// the cache key (empty when no op measures).
std::vector<double> measureDisplacementInPixels(std::vector<GeometryOp>& ops, const Scene& scene,
                                                const Transform& worldFromObject) {
  std::vector<double> cacheContext;
  for (GeometryOp& op : ops)
    if (auto* d = std::get_if<DisplaceOp>(&op); d && d->options.edgePixels > 0) {
      const PixelMeasure measure = PixelMeasure::of(scene, worldFromObject);
      d->options.pixelsBetween = measure.pixelsBetween();
      if (cacheContext.empty()) cacheContext = measure.cacheContext();
    }
  return cacheContext;
}

}  // namespace

// From the geometry cache when it holds the result (the stages then report "cached").
template <class Input>
PolygonMesh GeometryStage::runOps(const Node& objectNode, const Object& object, const Input& input,
                                  const std::string& source, std::vector<GeometryOp>& ops, Scene& scene) const {
  const std::vector<double> cacheContext = measureDisplacementInPixels(ops, scene, object.worldFromObject);
  std::optional<GeometryCacheKey> key;
  if (!options_->geometryCache.empty()) {
    key = geometryCacheKey(input, ops, cacheContext);
    std::string warning;
    if (std::optional<CachedGeometry> hit = readCachedGeometry(options_->geometryCache, *key, &warning)) {
      for (StageReport r : hit->reports) {
        r.details = "cached (" + formatSeconds(r.seconds) + " when computed)" + (r.details.empty() ? "" : "; " + r.details);
        r.seconds = 0;
        scene.geometryStages.push_back({object.name, r});
      }
      return std::move(hit->mesh);
    }
    if (!warning.empty()) scene.warnings.push_back(warning);
  }
  std::vector<StageReport> reports;
  PolygonMesh out;
  try {
    out = runGeometryPipeline(input, ops, source, &reports);
  } catch (const InputError& e) {
    throw InputError(e.where(), e.problem() + " (geometry of " + objectNode.path() + " in " + *sceneFile_ + ")");
  }
  for (const StageReport& r : reports) scene.geometryStages.push_back({object.name, r});
  if (out.faceCount() == 0) objectNode.fail("the geometry operations left no faces");
  if (out.normals.empty()) computeVertexNormals(out);
  if (key && options_->writeGeometryCache) {
    std::string warning;
    CachedGeometry entry{std::move(out), std::move(reports)};
    if (!writeCachedGeometry(options_->geometryCache, *key, entry, &warning)) scene.warnings.push_back(warning);
    out = std::move(entry.mesh);
  }
  return out;
}

PolygonMesh GeometryStage::run(const Node& objectNode, const Object& object, const PolygonMesh& input,
                               const std::string& source, std::vector<GeometryOp>& ops, Scene& scene) const {
  return runOps(objectNode, object, input, source, ops, scene);
}

PolygonMesh GeometryStage::run(const Node& objectNode, const Object& object, const PointCloud& input,
                               const std::string& source, std::vector<GeometryOp>& ops, Scene& scene) const {
  return runOps(objectNode, object, input, source, ops, scene);
}

}  // namespace geri::detail
