// glTF 2.0 both ways geri reads it: as a mesh file (geometry/src/io/read_gltf.cpp, the whole
// node tree flattened into one mesh) and as a scene include (scene/src/gltf_import.cpp and the
// scene/src/gltf_*.cpp it runs: objects, materials, lights, cameras, animations); both read
// accessors and primitives through geometry/src/io/gltf_primitive.cpp. Input starting with
// "glTF" is a .glb.
#include "fuzz_target.h"

#include "geri/geometry/mesh_io.h"
#include "geri/scene/scene.h"
#include "gltf_import.h"

#include <cstring>

GERI_FUZZ_TARGET(fuzz_gltf)(const uint8_t* data, size_t size) {
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string path = geri::fuzz::writeScratchFile(binary ? "fuzz.glb" : "fuzz.gltf", data, size);
  geri::fuzz::expectOnlyInputErrors([&] { geri::readMesh(path); });
  geri::fuzz::expectOnlyInputErrors([&] {
    geri::detail::GltfInclude include;
    include.path = path;
    include.where = "include";
    include.sceneFile = geri::fuzz::scratchDir() + "/scene.json";
    include.cameraIndex = 0;
    geri::Scene scene;
    geri::detail::importGltf(include, scene);
  });
  return 0;
}
