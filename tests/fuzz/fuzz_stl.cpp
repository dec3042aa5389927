// The STL reader: binary (told by its size) and ASCII, and the corner weld.
#include "fuzz_target.h"

#include "geri/geometry/mesh_io.h"

GERI_FUZZ_TARGET(fuzz_stl)(const uint8_t* data, size_t size) {
  const std::string path = geri::fuzz::writeScratchFile("fuzz.stl", data, size);
  geri::fuzz::expectOnlyInputErrors([&] { geri::readMesh(path); });
  return 0;
}
