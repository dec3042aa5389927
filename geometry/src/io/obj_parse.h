// geri's own parser of OBJ's statements, in parallel over chunks of the file (read_obj.cpp
// turns what it returns into a PolygonMesh). It reads what tinyobjloader reads, to the same
// numbers; a file holding anything it does not read exactly as tinyobjloader would (the list is
// at the top of obj_parse.cpp: all of it rare, most of it errors) it declines, and read_obj.cpp
// reads that file through tinyobjloader instead, so both give the same mesh, warnings and errors.
#pragma once

#include "geri/core/vec.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace geri::meshio {

// A corner's uv or normal index where the corner has none: tinyobjloader's -1.
constexpr uint32_t kObjNoIndex = UINT32_MAX;

// An 'mtllib' or 'usemtl' statement and where it stands among the faces; read_obj.cpp resolves
// them in file order, as tinyobjloader does, since a 'usemtl' finds only the names of the MTL
// files named before it.
struct ObjMaterialStatement {
  bool isLibrary = false;  // 'mtllib' (else 'usemtl')
  std::string argument;    // mtllib: the rest of the line after "mtllib "; usemtl: the name
  size_t facesBefore = 0;  // the faces before the statement in the file
};

// The statements of an OBJ file, in file order, before geri's checks.
struct ObjStatements {
  std::vector<Vec3f> positions;  // 'v' (missing coordinates 0)
  std::vector<Vec3f> colors;     // the r g b after x y z when every 'v' has them, else empty
  std::vector<Vec2f> texcoords;  // 'vt' (u v; a w dropped)
  std::vector<Vec3f> normals;    // 'vn'
  std::vector<uint32_t> faceSizes;
  // Per face corner: zero-based, relative (negative) indices resolved against the statements
  // before the face, kept as the bit patterns of tinyobjloader's int indices, so out-of-range
  // and negative results stay for read_obj.cpp to check. texcoordIndices and normalIndices hold
  // kObjNoIndex for a corner without one, and are empty when no corner has one.
  std::vector<uint32_t> vertexIndices, texcoordIndices, normalIndices;
  std::vector<ObjMaterialStatement> materialStatements;
};

struct ObjParseOptions {
  // The file is cut into chunks of about this many bytes (at line starts), parsed in parallel;
  // the result does not depend on it (tests make it small to cut inside every statement).
  size_t chunkBytes = size_t(1) << 19;
};

// Parses `text` into `out`; false (and `out` unspecified) when the text holds something left to
// tinyobjloader. The result is the same for every thread count and chunk size.
bool parseObjStatements(std::string_view text, const ObjParseOptions& options, ObjStatements& out);

}  // namespace geri::meshio
