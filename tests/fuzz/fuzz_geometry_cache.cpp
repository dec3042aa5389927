// The geometry cache's entry reader (scene/src/geometry_cache.cpp): the input as a file would
// hold it (the header's checks), and the input as the payload behind a header made valid for
// it, so that mutations get past the checksum to the reports' and the mesh's parser, whose
// counts and indices must be checked before anything is allocated or used.
#include "fuzz_target.h"

#include "geometry_cache.h"

#include <cstring>
#include <stdexcept>

GERI_FUZZ_TARGET(fuzz_geometry_cache)(const uint8_t* data, size_t size) {
  using namespace geri::detail;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  GeometryCacheKey key;
  if (size >= 32) std::memcpy(key.bytes.data(), data + 16, 16);  // the key the header names
  for (const std::string& entry : {bytes, geometryCacheEntry(key, bytes)}) {
    try {
      const CachedGeometry decoded = decodeCachedGeometry(entry, key);
      // A decoded mesh passed every check: its indices may be used.
      for (uint32_t v : decoded.mesh.faceIndices) (void)decoded.mesh.positions.at(v);
    } catch (const std::runtime_error&) {
    }
  }
  return 0;
}
