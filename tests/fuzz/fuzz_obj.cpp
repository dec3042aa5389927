// The OBJ reader (and the MTL library an OBJ names): the input up to a line "#---mtl---" is
// the OBJ, the rest (if any) the file fuzz.mtl beside it, which the OBJ may name with
// "mtllib fuzz.mtl".
#include "fuzz_target.h"

#include "geri/geometry/mesh_io.h"

#include <cstdio>
#include <string_view>

GERI_FUZZ_TARGET(fuzz_obj)(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kMarker = "#---mtl---\n";
  const size_t split = bytes.find(kMarker);
  const std::string mtlPath = geri::fuzz::scratchDir() + "/fuzz.mtl";
  if (split == std::string_view::npos) {
    std::remove(mtlPath.c_str());
  } else {
    const size_t mtlStart = split + kMarker.size();
    geri::fuzz::writeScratchFile("fuzz.mtl", data + mtlStart, size - mtlStart);
  }
  const std::string path =
      geri::fuzz::writeScratchFile("fuzz.obj", data, split == std::string_view::npos ? size : split);
  geri::fuzz::expectOnlyInputErrors([&] { geri::readMesh(path); });
  return 0;
}
