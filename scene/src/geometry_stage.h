// Private to the scene loader: the geometry stage for one object of a scene file. Its ops run on
// the object-space mesh (or point cloud) with the stage reports going to the scene; the geometry
// cache (geometry_cache.h) is asked first and filled after, as SceneOptions say; a displacement
// refined to a size in pixels (edge_pixels) is measured against the scene's camera and image.
#pragma once

#include "geri/geometry/mesh.h"
#include "geri/geometry/pipeline.h"
#include "geri/geometry/point_cloud.h"
#include "geri/scene/load_scene.h"
#include "geri/scene/scene.h"
#include "json_reader.h"

#include <string>
#include <vector>

namespace geri::detail {

class GeometryStage {
 public:
  // `sceneFile` names the scene file in messages; both must outlive the stage.
  GeometryStage(const SceneOptions& options, const std::string& sceneFile) : options_(&options), sceneFile_(&sceneFile) {}

  // The mesh `ops` make of `input` for `object` (written at `objectNode`; its name labels the
  // stage reports, its placement is what pixel sizes are measured under); `source` names the
  // input's file in the ops' messages. Every displacement refined by pixels gets its measure
  // in `ops`. Appends the stage reports to scene.geometryStages and cache problems to
  // scene.warnings; throws InputError when an op fails or leaves no faces. The result has
  // vertex normals.
  PolygonMesh run(const Node& objectNode, const Object& object, const PolygonMesh& input, const std::string& source,
                  std::vector<GeometryOp>& ops, Scene& scene) const;
  // The same for a point cloud, which the ops (starting with reconstruct) turn into a surface.
  PolygonMesh run(const Node& objectNode, const Object& object, const PointCloud& input, const std::string& source,
                  std::vector<GeometryOp>& ops, Scene& scene) const;

 private:
  template <class Input>
  PolygonMesh runOps(const Node& objectNode, const Object& object, const Input& input, const std::string& source,
                     std::vector<GeometryOp>& ops, Scene& scene) const;

  const SceneOptions* options_;
  const std::string* sceneFile_;
};

}  // namespace geri::detail
