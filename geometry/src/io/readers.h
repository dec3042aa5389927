// The per-format mesh readers behind readMesh() and the few helpers they share. Private to
// geri_geometry: callers go through geri/geometry/mesh_io.h.
#pragma once

#include "geri/core/error.h"
#include "geri/geometry/mesh.h"
#include "geri/geometry/mesh_io.h"
#include "geri/geometry/point_cloud.h"

#include "obj_parse.h"

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace geri::meshio {

// Each reader returns the mesh as the file describes it and throws InputError on malformed
// input, and adds to `warnings` what it read past in a valid file. None of them calls
// checkMeshIndices(): readMesh() does that once for all formats.
PolygonMesh readObj(const std::string& path, MeshReadWarnings& warnings);
PolygonMesh readPly(const std::string& path, MeshReadWarnings& warnings);
PolygonMesh readOff(const std::string& path, MeshReadWarnings& warnings);
PolygonMesh readStl(const std::string& path, MeshReadWarnings& warnings);
PolygonMesh readGltf(const std::string& path, bool binary, MeshReadWarnings& warnings);
// readObj with its parser chosen and its chunks sized, for the tests that compare the parsers:
// geri's (obj_parse.h; a file it declines through tinyobjloader, as readObj reads), or
// tinyobjloader alone. `parsedBy`, when given, says which one read the file.
enum class ObjParser { Geri, Tinyobjloader };
struct ObjReadOptions {
  ObjParseOptions parse;
  bool geriParser = true;
};
PolygonMesh readObj(const std::string& path, MeshReadWarnings& warnings, const ObjReadOptions& options,
                    ObjParser* parsedBy);
// The vertices alone, for point clouds (readPointCloud): PLY's vertex element (a face element,
// if any, skipped) and OBJ's 'v' and 'vn' lines (normals only when there is one per 'v').
PointCloud readPlyPoints(const std::string& path);
PointCloud readObjPoints(const std::string& path);

// The whole file's bytes, read into memory (not mapped: see read_mesh.cpp), for the readers
// that parse from memory. Throws InputError when it cannot be opened or read.
class FileBytes {
 public:
  explicit FileBytes(const std::string& path);
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;

  std::string_view view() const { return {data_, size_}; }

 private:
  const char* data_ = nullptr;
  size_t size_ = 0;
  std::unique_ptr<char[]> storage_;
};

// Reserves room for `count` elements in an array the reader is about to fill front to back,
// and on Linux asks for transparent huge pages for it: the page faults of filling tens of
// megabytes in 4 KiB pages otherwise cost more than the parsing.
void adviseHugePages(const void* data, size_t bytes);
template <class T>
void reserveForFilling(std::vector<T>& array, size_t count) {
  array.reserve(count);
  adviseHugePages(array.data(), array.capacity() * sizeof(T));
}

// Parse a number that must fill [begin, end) exactly (an optional leading '+' allowed, as
// strtod would). Return false on anything else. parseDouble accepts nan/inf: the readers
// reject those themselves with a better message.
bool parseDouble(const char* begin, const char* end, double& out);
bool parseInteger(const char* begin, const char* end, long long& out);

[[noreturn]] inline void fail(const std::string& path, int line, const std::string& element,
                              const std::string& problem) {
  throw InputError(SourceLocation{path, line, 0, element}, problem);
}

// Whether `count` records of at least `minBytesEach` bytes can fit in `availableBytes`; the
// readers ask this before trusting a count from a header enough to allocate for it.
inline bool countFits(unsigned long long count, unsigned long long minBytesEach,
                      unsigned long long availableBytes) {
  return minBytesEach == 0 || count <= availableBytes / minBytesEach;
}

}  // namespace geri::meshio
