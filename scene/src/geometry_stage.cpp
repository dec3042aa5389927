#include "geometry_stage.h"

#include "geometry_cache.h"
#include "geri/core/error.h"
#include "geri/geometry/mesh_ops.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <utility>

namespace geri::detail {

namespace {

// The length in pixels at the camera of the segment between two object-space points (0 behind
// the camera): its world length over the pixel's width at the midpoint's depth.
std::function<float(const Vec3f&, const Vec3f&)> pixelMeasure(const Scene& scene, const Transform& worldFromObject) {
  const Camera& c = scene.camera;
  const Vec3f position = c.position, forward = normalize(c.lookAt - c.position);
  const float pixelsPerUnitAtUnitDepth =
      float(scene.render.height) / (2.0f * std::tan(c.fovY * float(M_PI) / 360.0f));
  // Closer than 1 % of the distance to look_at counts as that close: refining without bound
  // where a surface passes through the eye would only fill memory.
  const float nearest = 0.01f * length(c.lookAt - c.position);
  return [=](const Vec3f& a, const Vec3f& b) {
    const Vec3f wa = worldFromObject.applyToPoint(a), wb = worldFromObject.applyToPoint(b);
    const float depth = dot(0.5f * (wa + wb) - position, forward);
    if (!(depth > 0)) return 0.0f;
    return length(wa - wb) * pixelsPerUnitAtUnitDepth / std::max(depth, nearest);
  };
}

// What pixelMeasure() reads, in the order it reads it.
std::vector<double> pixelMeasureInputs(const Scene& scene, const Transform& worldFromObject) {
  const Camera& c = scene.camera;
  std::vector<double> inputs{c.position.x, c.position.y, c.position.z, c.lookAt.x, c.lookAt.y, c.lookAt.z,
                             c.fovY,       double(scene.render.height)};
  inputs.insert(inputs.end(), worldFromObject.rowMajor().begin(), worldFromObject.rowMajor().end());
  return inputs;
}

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
      d->options.pixelsBetween = pixelMeasure(scene, worldFromObject);
      if (cacheContext.empty()) cacheContext = pixelMeasureInputs(scene, worldFromObject);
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
