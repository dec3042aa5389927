// The PLY reader: ASCII and both binary byte orders (the header says which).
#include "fuzz_target.h"

#include "geri/geometry/mesh_io.h"

GERI_FUZZ_TARGET(fuzz_ply)(const uint8_t* data, size_t size) {
  const std::string path = geri::fuzz::writeScratchFile("fuzz.ply", data, size);
  geri::fuzz::expectOnlyInputErrors([&] { geri::readMesh(path); });
  return 0;
}
