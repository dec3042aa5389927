// Reading a scene file (JSON, docs/scene-format.md) into a Scene.
#pragma once

#include "geri/scene/scene.h"

#include <functional>
#include <string>

namespace geri {

struct SceneOptions {
  // A folder where the geometry stage's results are kept between loads (scene/src/
  // geometry_cache.h): an object whose mesh, ops and parameters were seen before skips its ops.
  // Empty: no cache.
  std::string geometryCache;
  // With a cache: false only reads it (a dry run that should leave no files).
  bool writeGeometryCache = true;
  // Changes to the "render" block (the command line's --resolution, --spp, …), made as soon as
  // it is read: what the geometry stage measures against the image (displacement's
  // edge_pixels) then sees the size that will be rendered.
  std::function<void(RenderSettings&)> overrideRender;
};

// Loads and checks the scene at `path`, reads its meshes and runs them through the geometry
// stage. Throws InputError naming the file, the line and column and the key path of the first
// problem; unknown keys are errors (with a did-you-mean). Repairs are listed in Scene::warnings.
Scene loadScene(const std::string& path, const SceneOptions& options = {});

// As loadScene, from text in memory; `path` names it in messages and anchors relative paths.
Scene loadSceneFromText(const std::string& text, const std::string& path, const SceneOptions& options = {});

// An XXH3 of what `scene` was made from: the scene text, then the bytes of every file it names
// — includes, meshes, point clouds, displacement and material textures — in reading order, each
// with its length (not its path: the same scene from another folder hashes the same). Files
// those files name in turn (an OBJ's MTL, a .gltf's external buffers) are not read again here.
// A file that cannot be read counts as empty. 16 lower-case hex digits.
std::string sceneInputsHash(const Scene& scene);

// Only the scene's "render" block (the top-level keys checked, the objects neither read nor
// run through the geometry stage): for tools that need the output names and frames of a
// sequence at once, such as `geri farm status`.
RenderSettings loadRenderSettings(const std::string& path);

}  // namespace geri
