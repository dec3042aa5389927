// STL, binary and ASCII, read by us (Debian packages no STL library). STL stores every triangle
// with its own three corners; they are welded here so the geometry stage sees one connected
// surface. The weld merges corners whose float32 positions are equal (tolerance zero, -0 equal
// to +0): exporters write a shared corner from the same float, bit for bit, and any tolerance
// would merge distinct vertices of a fine mesh while a gap a tolerance would close is a
// modelling fault the validation reports. Facet normals are ignored: the winding gives the
// orientation (the format says counter-clockwise seen from outside) and vertex normals are
// computed as for other meshes.
#include "readers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

namespace geri::meshio {

namespace {

constexpr size_t kBinaryHeaderBytes = 80;
constexpr size_t kBinaryPreambleBytes = kBinaryHeaderBytes + 4;  // header and triangle count
constexpr size_t kBinaryTriangleBytes = 50;  // normal, three corners (12 float32), 2 attribute bytes

// Corners to vertices, first occurrence first, so the result depends on the file alone.
class CornerWelder {
 public:
  explicit CornerWelder(PolygonMesh& mesh) : mesh_(mesh) {}

  void add(Vec3f p) {
    // -0 and +0 are the same position; adding 0.0f turns -0 into +0 and changes nothing else.
    p = Vec3f(p.x + 0.0f, p.y + 0.0f, p.z + 0.0f);
    Key key;
    std::memcpy(key.bits, &p.x, 4);
    std::memcpy(key.bits + 1, &p.y, 4);
    std::memcpy(key.bits + 2, &p.z, 4);
    const auto [it, inserted] = vertexOf_.emplace(key, uint32_t(mesh_.positions.size()));
    if (inserted) mesh_.positions.push_back(p);
    mesh_.faceIndices.push_back(it->second);
  }

 private:
  struct Key {
    uint32_t bits[3];
    bool operator==(const Key& o) const { return bits[0] == o.bits[0] && bits[1] == o.bits[1] && bits[2] == o.bits[2]; }
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      uint64_t h = 0x9E3779B97F4A7C15ull;
      for (uint32_t b : k.bits) h = (h ^ b) * 0xBF58476D1CE4E5B9ull, h ^= h >> 31;
      return size_t(h);
    }
  };
  PolygonMesh& mesh_;
  std::unordered_map<Key, uint32_t, KeyHash> vertexOf_;
};

uint32_t littleEndianUInt32(const char* p) {
  const auto* b = reinterpret_cast<const unsigned char*>(p);
  return uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
}

float littleEndianFloat(const char* p) {
  const uint32_t bits = littleEndianUInt32(p);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

// Whether the file's size is exactly what its binary preamble declares: the test for binary
// STL. A leading "solid" proves nothing, many binary exporters start their header with it.
bool sizeMatchesBinary(std::string_view bytes) {
  if (bytes.size() < kBinaryPreambleBytes) return false;
  const uint64_t count = littleEndianUInt32(bytes.data() + kBinaryHeaderBytes);
  return kBinaryPreambleBytes + count * kBinaryTriangleBytes == bytes.size();
}

bool startsWithSolid(std::string_view bytes) {
  size_t p = 0;
  while (p < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[p]))) ++p;
  if (bytes.size() - p < 5) return false;
  for (size_t i = 0; i < 5; ++i)
    if (std::tolower(static_cast<unsigned char>(bytes[p + i])) != "solid"[i]) return false;
  return p + 5 == bytes.size() || std::isspace(static_cast<unsigned char>(bytes[p + 5]));
}

// Binary data, not text: a NUL or another control character other than white space.
bool looksBinary(std::string_view bytes) {
  const size_t n = std::min<size_t>(bytes.size(), 4096);
  for (size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    if (c < 32 && c != '\n' && c != '\r' && c != '\t' && c != '\f' && c != '\v') return true;
  }
  return false;
}

void readBinary(const std::string& path, std::string_view bytes, PolygonMesh& mesh, MeshReadWarnings& warnings) {
  const uint64_t count = littleEndianUInt32(bytes.data() + kBinaryHeaderBytes);
  if (count == 0)
    fail(path, 0, "header", "binary STL with 0 triangles; expected at least one triangle");
  reserveForFilling(mesh.faceIndices, size_t(count) * 3);
  reserveForFilling(mesh.faceSizes, size_t(count));
  mesh.faceSizes.assign(size_t(count), 3);
  CornerWelder welder(mesh);
  size_t withAttributeBytes = 0;
  for (uint64_t t = 0; t < count; ++t) {
    const char* record = bytes.data() + kBinaryPreambleBytes + t * kBinaryTriangleBytes;
    for (int corner = 0; corner < 3; ++corner) {
      const char* at = record + 12 + 12 * corner;  // past the facet normal
      const Vec3f p(littleEndianFloat(at), littleEndianFloat(at + 4), littleEndianFloat(at + 8));
      if (!isFinite(p))
        fail(path, 0, "triangle " + std::to_string(t),
             "corner " + std::to_string(corner) + " has a NaN or infinite coordinate; expected finite coordinates");
      welder.add(p);
    }
    if (record[48] != 0 || record[49] != 0) ++withAttributeBytes;
  }
  if (withAttributeBytes > 0)
    warnings.push_back(path + ": " + std::to_string(withAttributeBytes) + " of " + std::to_string(count) +
                       " triangles have non-zero attribute bytes (a colour in some exporters' conventions); ignored");
}

// ASCII STL, one statement a line:
//   solid [name] / facet normal nx ny nz / outer loop / vertex x y z (three times) / endloop /
//   endfacet / endsolid [name]
// Keywords in any case; several solids in one file are read as one mesh.
class AsciiStlParser {
 public:
  AsciiStlParser(const std::string& path, std::string_view text, PolygonMesh& mesh, MeshReadWarnings& warnings)
      : path_(path), text_(text), mesh_(mesh), warnings_(warnings), welder_(mesh) {}

  void parse() {
    enum class State { OutsideSolid, InSolid, InFacet, InLoop, LoopDone };
    State state = State::OutsideSolid;
    int corners = 0;
    size_t pos = 0;
    for (line_ = 1; pos < text_.size(); ++line_) {
      size_t end = text_.find('\n', pos);
      if (end == std::string_view::npos) end = text_.size();
      splitWords(pos, end);
      pos = end + 1;
      if (words_.empty()) continue;
      const std::string keyword = lower(words_[0]);
      switch (state) {
        case State::OutsideSolid:
          if (keyword != "solid") broken("'solid [name]'");
          state = State::InSolid;
          break;
        case State::InSolid:
          if (keyword == "endsolid") {
            state = State::OutsideSolid;
            break;
          }
          if (keyword != "facet" || words_.size() != 5 || lower(words_[1]) != "normal" || !numbers(2))
            broken("'facet normal <nx> <ny> <nz>' or 'endsolid'");
          state = State::InFacet;
          break;
        case State::InFacet:
          if (keyword != "outer" || words_.size() != 2 || lower(words_[1]) != "loop") broken("'outer loop'");
          state = State::InLoop;
          corners = 0;
          break;
        case State::InLoop:
          if (keyword == "endloop" && words_.size() == 1 && corners == 3) {
            state = State::LoopDone;
            break;
          }
          if (keyword == "endloop" || (keyword == "vertex" && corners == 3))
            fail(path_, line_, "facet " + std::to_string(mesh_.faceSizes.size()),
                 "a loop of " + std::string(corners == 3 ? "more than 3" : std::to_string(corners)) +
                     " vertices; expected exactly 3 'vertex <x> <y> <z>' lines per facet");
          if (keyword != "vertex" || words_.size() != 4 || !numbers(1)) broken("'vertex <x> <y> <z>'");
          {
            const Vec3f p{float(values_[0]), float(values_[1]), float(values_[2])};
            if (!isFinite(p))
              fail(path_, line_, "facet " + std::to_string(mesh_.faceSizes.size()),
                   "vertex coordinate is NaN, infinite or too large for a float; expected finite coordinates");
            welder_.add(p);
          }
          ++corners;
          break;
        case State::LoopDone:
          if (keyword != "endfacet" || words_.size() != 1) broken("'endfacet'");
          mesh_.faceSizes.push_back(3);
          state = State::InSolid;
          break;
      }
    }
    if (state == State::InFacet || state == State::InLoop || state == State::LoopDone)
      fail(path_, line_ - 1, "facet " + std::to_string(mesh_.faceSizes.size()),
           "the file ends inside a facet; expected it to end with 'endfacet' and 'endsolid' (is the file truncated?)");
    if (mesh_.faceSizes.empty())
      fail(path_, line_ - 1, "", "ASCII STL without facets; expected at least one 'facet normal ... endfacet'");
    if (state == State::InSolid)
      warnings_.push_back(path_ + ": the file ends without 'endsolid' after its last facet; read as if it had one");
  }

 private:
  static std::string lower(std::string_view word) {
    std::string s(word);
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
  }

  void splitWords(size_t begin, size_t end) {
    words_.clear();
    size_t p = begin;
    while (p < end) {
      while (p < end && std::isspace(static_cast<unsigned char>(text_[p]))) ++p;
      const size_t start = p;
      while (p < end && !std::isspace(static_cast<unsigned char>(text_[p]))) ++p;
      if (p > start) words_.push_back(text_.substr(start, p - start));
    }
  }

  // Words [first, first + 3) as numbers into values_.
  bool numbers(size_t first) {
    for (size_t i = 0; i < 3; ++i)
      if (!parseDouble(words_[first + i].data(), words_[first + i].data() + words_[first + i].size(), values_[i]))
        return false;
    return true;
  }

  [[noreturn]] void broken(const std::string& expected) {
    std::string shown;
    for (std::string_view w : words_) shown += (shown.empty() ? "" : " ") + std::string(w);
    if (shown.size() > 60) shown = shown.substr(0, 60) + "...";
    fail(path_, line_, mesh_.faceSizes.empty() && expected == "'solid [name]'" ? "" : "facet " + std::to_string(mesh_.faceSizes.size()),
         "'" + shown + "' is not a valid STL statement here; expected " + expected);
  }

  const std::string& path_;
  std::string_view text_;
  PolygonMesh& mesh_;
  MeshReadWarnings& warnings_;
  CornerWelder welder_;
  int line_ = 0;
  std::vector<std::string_view> words_;
  double values_[3] = {0, 0, 0};
};

}  // namespace

PolygonMesh readStl(const std::string& path, MeshReadWarnings& warnings) {
  const FileBytes file(path);
  const std::string_view bytes = file.view();
  PolygonMesh mesh;
  if (sizeMatchesBinary(bytes)) {
    readBinary(path, bytes, mesh, warnings);
    return mesh;
  }
  if (startsWithSolid(bytes) && !looksBinary(bytes)) {
    AsciiStlParser(path, bytes, mesh, warnings).parse();
    return mesh;
  }
  if (bytes.size() < kBinaryPreambleBytes)
    fail(path, 0, "header",
         "the file has " + std::to_string(bytes.size()) +
             " bytes, too short for binary STL (an 80-byte header and a triangle count) and it does not start with "
             "'solid'; expected a binary or ASCII STL file");
  const uint64_t count = littleEndianUInt32(bytes.data() + kBinaryHeaderBytes);
  const uint64_t expected = kBinaryPreambleBytes + count * kBinaryTriangleBytes;
  const uint64_t held = (bytes.size() - kBinaryPreambleBytes) / kBinaryTriangleBytes;
  fail(path, 0, "header",
       "binary STL header declares " + std::to_string(count) + " triangles (" + std::to_string(expected) +
           " bytes) but the file has " + std::to_string(bytes.size()) + " bytes" +
           (expected > bytes.size() ? " (room for " + std::to_string(held) + " triangles; is the file truncated?)"
                                    : "") +
           "; expected 84 + 50 bytes per triangle, or ASCII STL starting with 'solid'");
}

}  // namespace geri::meshio
