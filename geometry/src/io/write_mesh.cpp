// The mesh writers behind writeMesh(): each format is formatted straight into a reused 8 MiB
// buffer (shortest round-trip float text for the text formats) that is written to a temporary file
// beside the target whenever it fills, and the finished file is renamed into place. A buffer of the
// whole file costs a page fault per 4 KiB on first touch: for a 5M-face binary PLY (~95 MB) it took
// 0.8–1.1 s against 0.1–0.3 s chunked (2-core VM under load).
#include "geri/geometry/mesh_write.h"

#include "geri/core/error.h"
#include "geri/core/srgb.h"
#include "geri/geometry/mesh_ops.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

namespace geri {

namespace fs = std::filesystem;

namespace {

using ExtraScalars = std::vector<std::pair<std::string, const std::vector<float>*>>;

std::string lowercaseExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return ext;
}

[[noreturn]] void failInput(const std::string& path, const std::string& element, const std::string& problem) {
  throw InputError(SourceLocation{path, 0, 0, element}, problem);
}

// The temporary file a mesh is written to, with the buffer it is formatted into: writers ask
// for room for a line (reserve), fill it through a raw pointer and commit. finish() flushes,
// closes and renames the file into place; a file never finished is removed. Errors are
// RuntimeErrors naming the target path.
class OutputFile {
 public:
  explicit OutputFile(const std::string& path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  char* reserve(size_t n) {
    if (used_ + n > capacity_) makeRoom(n);
    return buffer_.get() + used_;
  }
  void commit(char* end) { used_ = size_t(end - buffer_.get()); }
  void append(const std::string& text) {
    char* p = reserve(text.size());
    std::memcpy(p, text.data(), text.size());
    commit(p + text.size());
  }
  void finish();

 private:
  void makeRoom(size_t n);
  void flush();
  [[noreturn]] void fail(const std::string& what, int error);

  static constexpr size_t kChunk = size_t(8) << 20;
  std::string path_;
  fs::path temporary_;
  int fd_ = -1;
  std::unique_ptr<char[]> buffer_;
  size_t capacity_ = 0, used_ = 0;
};

// Shortest decimal text that reads back as the same float (at most 15 characters for a float).
constexpr size_t kMaxFloatChars = 16;
constexpr size_t kMaxUIntChars = 10;

inline char* putFloat(char* p, float v) { return std::to_chars(p, p + kMaxFloatChars, v).ptr; }
inline char* putUInt(char* p, uint64_t v) { return std::to_chars(p, p + 20, v).ptr; }

// Which attribute value each output vertex carries, for formats (PLY) that only have per-vertex
// attributes: identical to the mesh's vertices unless normals, UVs or colours are per corner, in
// which case a vertex is split into one output vertex per distinct (normal, uv, colour)
// combination of its corners.
struct VertexLayout {
  bool split = false;
  std::vector<uint32_t> position;  // per output vertex: source vertex (split only)
  std::vector<uint32_t> normal;    // per output vertex: index into normals.values (split only)
  std::vector<uint32_t> uv;        // per output vertex: index into uvs.values (split only)
  std::vector<uint32_t> color;     // per output vertex: index into colors.values (split only)
  std::vector<uint32_t> cornerVertex;  // per corner: output vertex (split only)

  size_t count(const PolygonMesh& mesh) const { return split ? position.size() : mesh.positions.size(); }
};

VertexLayout splitVerticesByCorner(const PolygonMesh& mesh) {
  VertexLayout layout;
  if (!mesh.normals.perCorner() && !mesh.uvs.perCorner() && !mesh.colors.perCorner()) return layout;
  layout.split = true;
  const size_t vertexCount = mesh.positions.size();
  const size_t cornerCount = mesh.faceIndices.size();
  const bool hasNormals = !mesh.normals.empty(), hasUvs = !mesh.uvs.empty();
  const auto normalOf = [&](size_t c) -> uint32_t {
    if (!hasNormals) return 0;
    return mesh.normals.perCorner() ? mesh.normals.indices[c] : mesh.faceIndices[c];
  };
  const auto uvOf = [&](size_t c) -> uint32_t {
    if (!hasUvs) return 0;
    return mesh.uvs.perCorner() ? mesh.uvs.indices[c] : mesh.faceIndices[c];
  };
  const bool hasColors = !mesh.colors.empty();
  const auto colorOf = [&](size_t c) -> uint32_t {
    if (!hasColors) return 0;
    return mesh.colors.perCorner() ? mesh.colors.indices[c] : mesh.faceIndices[c];
  };

  // The corners grouped by vertex (a counting sort), so each vertex's distinct attribute
  // combinations are found by sorting its own few corners rather than through a global hash map.
  std::vector<uint32_t> start(vertexCount + 1, 0);
  for (uint32_t p : mesh.faceIndices) ++start[p + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<uint32_t> byVertex(cornerCount);
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t c = 0; c < cornerCount; ++c) byVertex[fill[mesh.faceIndices[c]]++] = uint32_t(c);
  }

  layout.cornerVertex.resize(cornerCount);
  layout.position.reserve(vertexCount);
  layout.normal.reserve(vertexCount);
  layout.uv.reserve(vertexCount);
  if (hasColors) layout.color.reserve(vertexCount);
  const auto key = [&](uint32_t c) { return std::make_tuple(normalOf(c), uvOf(c), colorOf(c)); };
  for (size_t v = 0; v < vertexCount; ++v) {
    uint32_t* first = byVertex.data() + start[v];
    uint32_t* last = byVertex.data() + start[v + 1];
    if (first == last) {
      // Referenced by no face: kept, with the per-vertex attributes it has (zero otherwise).
      layout.position.push_back(uint32_t(v));
      layout.normal.push_back(mesh.normals.perCorner() ? std::numeric_limits<uint32_t>::max() : uint32_t(v));
      layout.uv.push_back(mesh.uvs.perCorner() ? std::numeric_limits<uint32_t>::max() : uint32_t(v));
      if (hasColors)
        layout.color.push_back(mesh.colors.perCorner() ? std::numeric_limits<uint32_t>::max() : uint32_t(v));
      continue;
    }
    std::sort(first, last, [&](uint32_t a, uint32_t b) { return key(a) < key(b) || (key(a) == key(b) && a < b); });
    for (uint32_t* c = first; c != last; ++c) {
      if (c == first || key(*c) != key(c[-1])) {
        layout.position.push_back(uint32_t(v));
        layout.normal.push_back(normalOf(*c));
        layout.uv.push_back(uvOf(*c));
        if (hasColors) layout.color.push_back(colorOf(*c));
      }
      layout.cornerVertex[*c] = uint32_t(layout.position.size() - 1);
    }
  }
  return layout;
}

// The per-output-vertex attribute values; `missing` (max uint32) gives zeros.
inline Vec3f normalOfVertex(const PolygonMesh& mesh, const VertexLayout& layout, size_t v) {
  if (!layout.split) return mesh.normals.values[v];
  const uint32_t n = layout.normal[v];
  return n < mesh.normals.values.size() ? mesh.normals.values[n] : Vec3f(0.0f);
}
inline Vec2f uvOfVertex(const PolygonMesh& mesh, const VertexLayout& layout, size_t v) {
  if (!layout.split) return mesh.uvs.values[v];
  const uint32_t t = layout.uv[v];
  return t < mesh.uvs.values.size() ? mesh.uvs.values[t] : Vec2f();
}
// Linear colours leave as 8-bit sRGB, the convention of PLY readers (mesh.h).
inline uint8_t srgbByte(float linear) {
  return uint8_t(std::lround(std::clamp(srgbFromLinear(std::clamp(linear, 0.0f, 1.0f)), 0.0f, 1.0f) * 255.0f));
}
inline Vec3f colorOfVertex(const PolygonMesh& mesh, const VertexLayout& layout, size_t v) {
  if (!layout.split) return mesh.colors.values[v];
  const uint32_t k = layout.color[v];
  return k < mesh.colors.values.size() ? mesh.colors.values[k] : Vec3f(1.0f);
}
inline uint32_t positionOfVertex(const VertexLayout& layout, size_t v) {
  return layout.split ? layout.position[v] : uint32_t(v);
}
inline uint32_t vertexOfCorner(const PolygonMesh& mesh, const VertexLayout& layout, size_t c) {
  return layout.split ? layout.cornerVertex[c] : mesh.faceIndices[c];
}

void checkExtraScalars(const PolygonMesh& mesh, const ExtraScalars& extras, const std::string& path) {
  static const char* const kReserved[] = {"x", "y", "z", "nx", "ny", "nz", "u", "v"};
  for (size_t i = 0; i < extras.size(); ++i) {
    const std::string& name = extras[i].first;
    const std::string element = "vertex attribute '" + name + "'";
    if (name.empty()) failInput(path, element, "name is empty; expected a PLY property name");
    for (char c : name)
      if (static_cast<unsigned char>(c) <= ' ' || c == 127)
        failInput(path, element, "name contains white space or a control character; expected a PLY property name");
    for (const char* reserved : kReserved)
      if (name == reserved) failInput(path, element, "name is one of the standard vertex properties; choose another");
    if (!mesh.colors.empty() && (name == "red" || name == "green" || name == "blue"))
      failInput(path, element, "name is one of the vertex colour properties; choose another");
    for (size_t j = 0; j < i; ++j)
      if (extras[j].first == name) failInput(path, element, "name is given twice; expected unique names");
    if (!extras[i].second) failInput(path, element, "has no values (null)");
    if (extras[i].second->size() != mesh.positions.size())
      failInput(path, element,
                "has " + std::to_string(extras[i].second->size()) + " values; expected one per vertex (" +
                    std::to_string(mesh.positions.size()) + ")");
  }
}

// ---- PLY ------------------------------------------------------------------------------------

constexpr bool kHostIsLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

inline char* putLittleEndian32(char* p, uint32_t bits) {
  if (!kHostIsLittleEndian) bits = __builtin_bswap32(bits);
  std::memcpy(p, &bits, 4);
  return p + 4;
}
inline char* putLittleEndianFloat(char* p, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  return putLittleEndian32(p, bits);
}

std::string plyHeader(const PolygonMesh& mesh, size_t vertexCount, const ExtraScalars& extras, bool binary,
                      bool wideCounts, bool unsignedIndices) {
  std::string h = "ply\nformat ";
  h += binary ? "binary_little_endian 1.0\n" : "ascii 1.0\n";
  h += "comment written by geri\n";
  h += "element vertex " + std::to_string(vertexCount) + "\n";
  h += "property float x\nproperty float y\nproperty float z\n";
  if (!mesh.normals.empty()) h += "property float nx\nproperty float ny\nproperty float nz\n";
  if (!mesh.uvs.empty()) h += "property float u\nproperty float v\n";
  if (!mesh.colors.empty()) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const auto& extra : extras) h += "property float " + extra.first + "\n";
  h += "element face " + std::to_string(mesh.faceSizes.size()) + "\n";
  h += std::string("property list ") + (wideCounts ? "uint" : "uchar") + (unsignedIndices ? " uint" : " int") +
       " vertex_indices\n";
  h += "end_header\n";
  return h;
}

void plyBinary(const PolygonMesh& mesh, const VertexLayout& layout, const ExtraScalars& extras,
               const std::string& header, bool wideCounts, OutputFile& out) {
  out.append(header);
  const size_t vertexCount = layout.count(mesh);
  const bool hasNormals = !mesh.normals.empty(), hasUvs = !mesh.uvs.empty();
  const bool hasColors = !mesh.colors.empty();
  const size_t vertexBytes = 4 * (3 + (hasNormals ? 3 : 0) + (hasUvs ? 2 : 0) + extras.size()) + (hasColors ? 3 : 0);
  for (size_t v = 0; v < vertexCount; ++v) {
    char* p = out.reserve(vertexBytes);
    const uint32_t source = positionOfVertex(layout, v);
    const Vec3f& position = mesh.positions[source];
    p = putLittleEndianFloat(p, position.x);
    p = putLittleEndianFloat(p, position.y);
    p = putLittleEndianFloat(p, position.z);
    if (hasNormals) {
      const Vec3f n = normalOfVertex(mesh, layout, v);
      p = putLittleEndianFloat(p, n.x);
      p = putLittleEndianFloat(p, n.y);
      p = putLittleEndianFloat(p, n.z);
    }
    if (hasUvs) {
      const Vec2f t = uvOfVertex(mesh, layout, v);
      p = putLittleEndianFloat(p, t.x);
      p = putLittleEndianFloat(p, t.y);
    }
    if (hasColors) {
      const Vec3f c = colorOfVertex(mesh, layout, v);
      *p++ = char(srgbByte(c.x)), *p++ = char(srgbByte(c.y)), *p++ = char(srgbByte(c.z));
    }
    for (const auto& extra : extras) p = putLittleEndianFloat(p, (*extra.second)[source]);
    out.commit(p);
  }
  size_t corner = 0;
  for (const uint32_t size : mesh.faceSizes) {
    char* p = out.reserve(4 + 4 * size_t(size));
    if (wideCounts) p = putLittleEndian32(p, size);
    else *p++ = char(uint8_t(size));
    for (uint32_t k = 0; k < size; ++k, ++corner) p = putLittleEndian32(p, vertexOfCorner(mesh, layout, corner));
    out.commit(p);
  }
}

void plyAscii(const PolygonMesh& mesh, const VertexLayout& layout, const ExtraScalars& extras,
              const std::string& header, OutputFile& out) {
  out.append(header);
  const size_t vertexCount = layout.count(mesh);
  const bool hasNormals = !mesh.normals.empty(), hasUvs = !mesh.uvs.empty();
  const bool hasColors = !mesh.colors.empty();
  const size_t floatsPerVertex = 3 + (hasNormals ? 3 : 0) + (hasUvs ? 2 : 0) + (hasColors ? 3 : 0) + extras.size();
  for (size_t v = 0; v < vertexCount; ++v) {
    char* p = out.reserve(floatsPerVertex * (kMaxFloatChars + 1));
    const uint32_t source = positionOfVertex(layout, v);
    const Vec3f& position = mesh.positions[source];
    p = putFloat(p, position.x), *p++ = ' ';
    p = putFloat(p, position.y), *p++ = ' ';
    p = putFloat(p, position.z);
    if (hasNormals) {
      const Vec3f n = normalOfVertex(mesh, layout, v);
      *p++ = ' ', p = putFloat(p, n.x);
      *p++ = ' ', p = putFloat(p, n.y);
      *p++ = ' ', p = putFloat(p, n.z);
    }
    if (hasUvs) {
      const Vec2f t = uvOfVertex(mesh, layout, v);
      *p++ = ' ', p = putFloat(p, t.x);
      *p++ = ' ', p = putFloat(p, t.y);
    }
    if (hasColors) {
      const Vec3f c = colorOfVertex(mesh, layout, v);
      *p++ = ' ', p = putUInt(p, srgbByte(c.x));
      *p++ = ' ', p = putUInt(p, srgbByte(c.y));
      *p++ = ' ', p = putUInt(p, srgbByte(c.z));
    }
    for (const auto& extra : extras) *p++ = ' ', p = putFloat(p, (*extra.second)[source]);
    *p++ = '\n';
    out.commit(p);
  }
  size_t corner = 0;
  for (const uint32_t size : mesh.faceSizes) {
    char* p = out.reserve((size + 1) * (kMaxUIntChars + 1));
    p = putUInt(p, size);
    for (uint32_t k = 0; k < size; ++k, ++corner) *p++ = ' ', p = putUInt(p, vertexOfCorner(mesh, layout, corner));
    *p++ = '\n';
    out.commit(p);
  }
}

// ---- OBJ and OFF ----------------------------------------------------------------------------

void objText(const PolygonMesh& mesh, OutputFile& out) {
  out.append("# written by geri\n");
  // Colours as `v x y z r g b`, sRGB in [0, 1] (the convention readers expect, mesh.h). OBJ has
  // no per-corner colours: a vertex takes its first corner's.
  std::vector<Vec3f> srgb;
  if (!mesh.colors.empty()) {
    srgb.assign(mesh.positions.size(), Vec3f(1.0f));
    if (!mesh.colors.perCorner()) {
      srgb = mesh.colors.values;
    } else {
      for (size_t c = mesh.faceIndices.size(); c-- > 0;) srgb[mesh.faceIndices[c]] = mesh.colors.values[mesh.colors.indices[c]];
    }
    // Full channels stay exactly 1 (the float formula gives 0.99999994).
    for (Vec3f& c : srgb)
      for (int k = 0; k < 3; ++k) c[k] = c[k] >= 1.0f ? 1.0f : std::clamp(srgbFromLinear(std::max(c[k], 0.0f)), 0.0f, 1.0f);
  }
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Vec3f& v = mesh.positions[i];
    char* p = out.reserve(6 * (kMaxFloatChars + 1) + 2);
    *p++ = 'v';
    *p++ = ' ', p = putFloat(p, v.x);
    *p++ = ' ', p = putFloat(p, v.y);
    *p++ = ' ', p = putFloat(p, v.z);
    if (!srgb.empty())
      for (int k = 0; k < 3; ++k) *p++ = ' ', p = putFloat(p, srgb[i][k]);
    *p++ = '\n';
    out.commit(p);
  }
  for (const Vec2f& t : mesh.uvs.values) {
    char* p = out.reserve(2 * (kMaxFloatChars + 1) + 3);
    *p++ = 'v', *p++ = 't';
    *p++ = ' ', p = putFloat(p, t.x);
    *p++ = ' ', p = putFloat(p, t.y);
    *p++ = '\n';
    out.commit(p);
  }
  for (const Vec3f& n : mesh.normals.values) {
    char* p = out.reserve(3 * (kMaxFloatChars + 1) + 3);
    *p++ = 'v', *p++ = 'n';
    *p++ = ' ', p = putFloat(p, n.x);
    *p++ = ' ', p = putFloat(p, n.y);
    *p++ = ' ', p = putFloat(p, n.z);
    *p++ = '\n';
    out.commit(p);
  }
  const bool hasNormals = !mesh.normals.empty(), hasUvs = !mesh.uvs.empty();
  size_t corner = 0;
  for (const uint32_t size : mesh.faceSizes) {
    char* p = out.reserve(size * (3 * (kMaxUIntChars + 1) + 1) + 2);
    *p++ = 'f';
    for (uint32_t k = 0; k < size; ++k, ++corner) {
      const uint32_t v = mesh.faceIndices[corner];
      *p++ = ' ', p = putUInt(p, uint64_t(v) + 1);
      if (hasUvs) *p++ = '/', p = putUInt(p, uint64_t(mesh.uvs.perCorner() ? mesh.uvs.indices[corner] : v) + 1);
      if (hasNormals) {
        if (!hasUvs) *p++ = '/';
        *p++ = '/', p = putUInt(p, uint64_t(mesh.normals.perCorner() ? mesh.normals.indices[corner] : v) + 1);
      }
    }
    *p++ = '\n';
    out.commit(p);
  }
}

void offText(const PolygonMesh& mesh, OutputFile& out) {
  out.append("OFF\n" + std::to_string(mesh.positions.size()) + " " + std::to_string(mesh.faceSizes.size()) + " 0\n");
  for (const Vec3f& v : mesh.positions) {
    char* p = out.reserve(3 * (kMaxFloatChars + 1));
    p = putFloat(p, v.x), *p++ = ' ';
    p = putFloat(p, v.y), *p++ = ' ';
    p = putFloat(p, v.z), *p++ = '\n';
    out.commit(p);
  }
  size_t corner = 0;
  for (const uint32_t size : mesh.faceSizes) {
    char* p = out.reserve((size + 1) * (kMaxUIntChars + 1));
    p = putUInt(p, size);
    for (uint32_t k = 0; k < size; ++k, ++corner) *p++ = ' ', p = putUInt(p, mesh.faceIndices[corner]);
    *p++ = '\n';
    out.commit(p);
  }
}

// ---- STL ------------------------------------------------------------------------------------

// STL holds triangles only, each with its own corners and a facet normal: polygons are
// triangulated as the geometry stage does (toTriangleMesh), normals, UVs and materials dropped.
struct StlTriangles {
  std::vector<Vec3f> positions;
  std::vector<uint32_t> corners;  // 3 per triangle
};

StlTriangles stlTriangles(const PolygonMesh& mesh) {
  StlTriangles out;
  const bool allTriangles = std::all_of(mesh.faceSizes.begin(), mesh.faceSizes.end(), [](uint32_t n) { return n == 3; });
  if (allTriangles) {
    out.positions = mesh.positions;
    out.corners = mesh.faceIndices;
    return out;
  }
  PolygonMesh shape;  // positions and faces alone: nothing to split vertices for
  shape.positions = mesh.positions;
  shape.faceSizes = mesh.faceSizes;
  shape.faceIndices = mesh.faceIndices;
  TriangleMesh triangles = toTriangleMesh(shape);
  out.positions = std::move(triangles.positions);
  out.corners = std::move(triangles.triangles);
  return out;
}

// The unit normal of the triangle's winding (right-handed), or zero for a degenerate one.
Vec3f facetNormal(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  const Vec3f n = cross(b - a, c - a);
  const float l = length(n);
  return l > 0.0f && std::isfinite(l) ? n / l : Vec3f(0.0f);
}

void stlBinary(const StlTriangles& mesh, OutputFile& out) {
  // The header must not start with "solid": readers that trust that word would take it for ASCII.
  std::string header = "binary STL written by geri";
  header.resize(80, ' ');
  out.append(header);
  char* p = out.reserve(4);
  p = putLittleEndian32(p, uint32_t(mesh.corners.size() / 3));
  out.commit(p);
  for (size_t t = 0; t < mesh.corners.size(); t += 3) {
    const Vec3f& a = mesh.positions[mesh.corners[t]];
    const Vec3f& b = mesh.positions[mesh.corners[t + 1]];
    const Vec3f& c = mesh.positions[mesh.corners[t + 2]];
    const Vec3f n = facetNormal(a, b, c);
    p = out.reserve(50);
    for (const Vec3f* v : {&n, &a, &b, &c}) {
      p = putLittleEndianFloat(p, v->x);
      p = putLittleEndianFloat(p, v->y);
      p = putLittleEndianFloat(p, v->z);
    }
    *p++ = 0, *p++ = 0;  // attribute bytes
    out.commit(p);
  }
}

void stlAscii(const StlTriangles& mesh, OutputFile& out) {
  out.append("solid geri\n");
  const auto putVec3 = [](char* p, const Vec3f& v) {
    p = putFloat(p, v.x), *p++ = ' ';
    p = putFloat(p, v.y), *p++ = ' ';
    return putFloat(p, v.z);
  };
  for (size_t t = 0; t < mesh.corners.size(); t += 3) {
    const Vec3f& a = mesh.positions[mesh.corners[t]];
    const Vec3f& b = mesh.positions[mesh.corners[t + 1]];
    const Vec3f& c = mesh.positions[mesh.corners[t + 2]];
    char* p = out.reserve(4 * 3 * (kMaxFloatChars + 1) + 128);
    const auto put = [&p](const char* text) {
      const size_t n = std::strlen(text);
      std::memcpy(p, text, n);
      p += n;
    };
    put("  facet normal "), p = putVec3(p, facetNormal(a, b, c));
    put("\n    outer loop\n");
    for (const Vec3f* v : {&a, &b, &c}) put("      vertex "), p = putVec3(p, *v), *p++ = '\n';
    put("    endloop\n  endfacet\n");
    out.commit(p);
  }
  out.append("endsolid geri\n");
}

// ---- Writing the bytes ----------------------------------------------------------------------

// A name beside `target` no other writer (process or thread) uses at the same time; hidden, so
// a half-written file is never mistaken for a finished one.
fs::path temporaryBeside(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  return target.parent_path() / ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                                 std::to_string(counter++));
}

OutputFile::OutputFile(const std::string& path) : path_(path) {
  const fs::path target(path);
  std::error_code ec;
  if (!target.parent_path().empty()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) throw RuntimeError(path + ": cannot create folder " + target.parent_path().string() + ": " + ec.message());
  }
  temporary_ = temporaryBeside(target);
  // O_EXCL: fail rather than write through an existing file (or a link someone placed there).
  fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) throw RuntimeError(path + ": cannot create the file: " + std::strerror(errno));
  buffer_.reset(new char[kChunk]);
  capacity_ = kChunk;
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!temporary_.empty()) {
    std::error_code ec;
    fs::remove(temporary_, ec);
  }
}

void OutputFile::fail(const std::string& what, int error) {
  throw RuntimeError(path_ + ": " + what + ": " + std::strerror(error));
}

void OutputFile::flush() {
  const char* p = buffer_.get();
  size_t left = used_;
  while (left > 0) {
    const ssize_t written = ::write(fd_, p, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      fail("cannot write the file", errno);
    }
    p += written;
    left -= size_t(written);
  }
  used_ = 0;
}

void OutputFile::makeRoom(size_t n) {
  flush();
  if (n > capacity_) {  // one record larger than the buffer (a face of millions of corners)
    buffer_.reset(new char[n]);
    capacity_ = n;
  }
}

void OutputFile::finish() {
  flush();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("cannot write the file", errno);
  std::error_code ec;
  fs::rename(temporary_, path_, ec);
  if (ec) throw RuntimeError(path_ + ": cannot move the finished file into place: " + ec.message());
  temporary_.clear();
}

}  // namespace

void writeMesh(const PolygonMesh& mesh, const std::string& path, const MeshWriteOptions& options) {
  enum class Format { Obj, Ply, Off, Stl };
  const std::string ext = lowercaseExtension(path);
  Format format;
  if (ext == ".obj") format = Format::Obj;
  else if (ext == ".ply") format = Format::Ply;
  else if (ext == ".off") format = Format::Off;
  else if (ext == ".stl") format = Format::Stl;
  else
    failInput(path, "",
              (ext.empty() ? std::string("mesh file name has no extension")
                           : "unsupported extension '" + ext + "' for writing a mesh") +
                  "; expected one of .obj, .ply, .off, .stl (case-insensitive)");

  if (!mesh.vertexAttributes.empty() && format != Format::Ply)
    failInput(path, "", "per-vertex attributes (" + mesh.vertexAttributes.front().name +
                            ", ...) can only be written to PLY; this is " + ext);
  // Each attribute component becomes one float property.
  std::vector<std::vector<float>> columns;
  ExtraScalars extras;
  for (const VertexAttribute& a : mesh.vertexAttributes) {
    if (a.components != 1 && a.components != 3)
      failInput(path, "", "attribute " + a.name + " has " + std::to_string(a.components) + " components; expected 1 or 3");
    if (a.values.size() != size_t(a.components) * mesh.positions.size())
      failInput(path, "", "attribute " + a.name + " has " + std::to_string(a.values.size()) + " values; expected " +
                              std::to_string(size_t(a.components) * mesh.positions.size()));
    for (int c = 0; c < a.components; ++c) {
      std::vector<float>& column = columns.emplace_back(mesh.positions.size());
      for (size_t v = 0; v < column.size(); ++v) column[v] = a.values[size_t(a.components) * v + c];
    }
  }
  size_t column = 0;
  for (const VertexAttribute& a : mesh.vertexAttributes) {
    static const char* const kSuffix[3] = {"_x", "_y", "_z"};
    for (int c = 0; c < a.components; ++c) extras.push_back({a.components == 1 ? a.name : a.name + kSuffix[c], &columns[column++]});
  }
  checkMeshIndices(mesh, path);
  checkExtraScalars(mesh, extras, path);

  if (format == Format::Ply) {
    const VertexLayout layout = splitVerticesByCorner(mesh);
    const size_t vertexCount = layout.count(mesh);
    const bool wideCounts = std::any_of(mesh.faceSizes.begin(), mesh.faceSizes.end(), [](uint32_t n) { return n > 255; });
    const bool unsignedIndices = vertexCount > size_t(std::numeric_limits<int32_t>::max());
    const std::string header = plyHeader(mesh, vertexCount, extras, options.binary, wideCounts, unsignedIndices);
    OutputFile out(path);
    if (options.binary) plyBinary(mesh, layout, extras, header, wideCounts, out);
    else plyAscii(mesh, layout, extras, header, out);
    out.finish();
    return;
  }
  if (format == Format::Stl) {
    const StlTriangles triangles = stlTriangles(mesh);
    if (triangles.corners.size() / 3 > std::numeric_limits<uint32_t>::max())
      failInput(path, "", std::to_string(triangles.corners.size() / 3) +
                              " triangles; binary STL holds at most 2^32 - 1");
    OutputFile out(path);
    if (options.binary) stlBinary(triangles, out);
    else stlAscii(triangles, out);
    out.finish();
    return;
  }
  OutputFile out(path);
  if (format == Format::Obj) objText(mesh, out);
  else offText(mesh, out);
  out.finish();
}

}  // namespace geri
