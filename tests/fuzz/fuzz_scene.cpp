// The scene loader, from text: JSON parsing, every key's checks, and the meshes and geometry
// ops a scene names. Mesh paths are relative to a scratch directory holding a few small meshes
// (cube.off, tetra.obj, quad.ply), so the seeds can reach the geometry stage; other names do
// not exist, which is an input error like any other.
#include "fuzz_target.h"

#include "geri/scene/load_scene.h"

#include <string>

namespace {

void writeMeshes() {
  static const char kCube[] =
      "OFF\n8 6 0\n-1 -1 -1\n1 -1 -1\n1 1 -1\n-1 1 -1\n-1 -1 1\n1 -1 1\n1 1 1\n-1 1 1\n"
      "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 3 0 4 7\n";
  static const char kTetra[] =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\n"
      "f 1/1 3/3 2/2\nf 1/1 2/2 4/3\nf 1/1 4/3 3/3\nf 2/2 3/3 4/1\n";
  static const char kQuad[] =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "property float u\nproperty float v\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0 1\n4 0 1 2 3\n";
  geri::fuzz::writeScratchFile("cube.off", reinterpret_cast<const uint8_t*>(kCube), sizeof kCube - 1);
  geri::fuzz::writeScratchFile("tetra.obj", reinterpret_cast<const uint8_t*>(kTetra), sizeof kTetra - 1);
  geri::fuzz::writeScratchFile("quad.ply", reinterpret_cast<const uint8_t*>(kQuad), sizeof kQuad - 1);
}

}  // namespace

GERI_FUZZ_TARGET(fuzz_scene)(const uint8_t* data, size_t size) {
  static const bool meshesWritten = (writeMeshes(), true);
  (void)meshesWritten;
  const std::string text(reinterpret_cast<const char*>(data), size);
  geri::fuzz::expectOnlyInputErrors([&] { geri::loadSceneFromText(text, geri::fuzz::scratchDir() + "/scene.json"); });
  return 0;
}
