// PLY (Stanford polygon format), ASCII and both binary byte orders, parsed from memory (Debian
// packages no PLY library). The header becomes element/property descriptions; one templated
// walker then reads the body through a binary or an ASCII value source, keeping vertex x y z
// (+ normals, uvs, colours) and the face index lists and stepping over everything else. Binary files in
// the usual layouts take shortcuts that skip the per-property dispatch.
#include "readers.h"

#include "geri/core/srgb.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace geri::meshio {

namespace {

enum class PlyType : uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool parsePlyType(const std::string& name, PlyType& type) {
  static const struct {
    const char* name;
    PlyType type;
  } kNames[] = {{"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
                {"uint8", PlyType::UInt8},   {"short", PlyType::Int16},     {"int16", PlyType::Int16},
                {"ushort", PlyType::UInt16}, {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
                {"int32", PlyType::Int32},   {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
                {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64},
                {"float64", PlyType::Float64}};
  for (const auto& entry : kNames)
    if (name == entry.name) {
      type = entry.type;
      return true;
    }
  return false;
}

size_t byteSize(PlyType type) {
  switch (type) {
    case PlyType::Int8: case PlyType::UInt8: return 1;
    case PlyType::Int16: case PlyType::UInt16: return 2;
    case PlyType::Int32: case PlyType::UInt32: case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 1;
}

bool isInteger(PlyType type) { return type != PlyType::Float32 && type != PlyType::Float64; }

// Whether an integral value read from ASCII is representable in `type`: binary values are by
// construction, and later code relies on that (casts, list lengths).
bool fitsIntegerType(double v, PlyType type) {
  switch (type) {
    case PlyType::Int8: return v >= -128 && v <= 127;
    case PlyType::UInt8: return v >= 0 && v <= 255;
    case PlyType::Int16: return v >= -32768 && v <= 32767;
    case PlyType::UInt16: return v >= 0 && v <= 65535;
    case PlyType::Int32: return v >= -2147483648.0 && v <= 2147483647.0;
    case PlyType::UInt32: return v >= 0 && v <= 4294967295.0;
    case PlyType::Float32: case PlyType::Float64: return true;
  }
  return false;
}

const char* integerTypeRange(PlyType type) {
  switch (type) {
    case PlyType::Int8: return "-128 to 127 (char)";
    case PlyType::UInt8: return "0 to 255 (uchar)";
    case PlyType::Int16: return "-32768 to 32767 (short)";
    case PlyType::UInt16: return "0 to 65535 (ushort)";
    case PlyType::Int32: return "-2^31 to 2^31 - 1 (int)";
    case PlyType::UInt32: return "0 to 2^32 - 1 (uint)";
    case PlyType::Float32: case PlyType::Float64: break;
  }
  return "a floating-point value";
}

// What the reader does with a property's values.
enum class Role : uint8_t { Skip, X, Y, Z, NormalX, NormalY, NormalZ, U, V, Red, Green, Blue, FaceIndices };
// Vertex values a record fills, one slot per role from X to Blue.
constexpr int kVertexSlots = int(Role::Blue) - int(Role::X) + 1;

struct PlyProperty {
  std::string name;
  bool isList = false;
  PlyType countType = PlyType::UInt8;  // lists only
  PlyType valueType = PlyType::Float32;
  Role role = Role::Skip;
};

struct PlyElement {
  std::string name;
  unsigned long long count = 0;
  std::vector<PlyProperty> properties;
  int headerLine = 0;

  // The fewest bytes one binary record can take (every list empty).
  unsigned long long minBinaryBytes() const {
    unsigned long long bytes = 0;
    for (const auto& p : properties) bytes += byteSize(p.isList ? p.countType : p.valueType);
    return bytes;
  }
  bool hasLists() const {
    for (const auto& p : properties)
      if (p.isList) return true;
    return false;
  }
};

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  size_t bodyOffset = 0;  // first byte after the end_header line
  int bodyLine = 0;       // line number of the first body line (for ASCII messages)
};

std::vector<std::string> splitWords(const char* begin, const char* end) {
  std::vector<std::string> words;
  const char* p = begin;
  while (p < end) {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    const char* start = p;
    while (p < end && *p != ' ' && *p != '\t' && *p != '\r') ++p;
    if (p > start) words.emplace_back(start, p);
  }
  return words;
}

// Lines whose first word is no PLY keyword are read as comments: Blender 2.4x wrote "Created
// by Blender3D 247 - www.blender.org, source file: ..." into the header, scanners write
// "obj_info ..." lines. One warning names the first of them and says how many there were.
PlyHeader parseHeader(std::string_view text, const std::string& path, MeshReadWarnings& warnings) {
  PlyHeader header;
  bool sawFormat = false;
  int firstUnknownLine = 0;
  std::string firstUnknownText;
  size_t unknownLines = 0;
  size_t pos = 0;
  int line = 0;
  for (;;) {
    const size_t newline = text.find('\n', pos);
    ++line;
    if (newline == std::string_view::npos)
      fail(path, line, "header", "file ends inside the header; expected a line 'end_header'");
    const auto words = splitWords(text.data() + pos, text.data() + newline);
    const size_t lineStart = pos;
    pos = newline + 1;

    if (line == 1) {
      if (words.size() != 1 || words[0] != "ply") {
        const bool utf16 = text.size() >= 2 && ((text[0] == '\xFF' && text[1] == '\xFE') || (text[0] == '\xFE' && text[1] == '\xFF'));
        fail(path, 1, "header", utf16 ? "the file is UTF-16 text; expected a PLY file (its header in ASCII)"
                                      : "file does not start with 'ply'; expected a PLY file");
      }
      continue;
    }
    if (words.empty()) continue;
    const std::string& keyword = words[0];
    if (keyword == "comment") continue;
    if (keyword == "end_header") break;
    if (keyword == "format") {
      if (sawFormat) fail(path, line, "header", "second 'format' line; expected exactly one");
      if (words.size() != 3)
        fail(path, line, "header", "malformed format line; expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      if (words[1] == "ascii") header.format = PlyFormat::Ascii;
      else if (words[1] == "binary_little_endian") header.format = PlyFormat::BinaryLittleEndian;
      else if (words[1] == "binary_big_endian") header.format = PlyFormat::BinaryBigEndian;
      else
        fail(path, line, "header",
             "unknown format '" + words[1] + "'; expected ascii, binary_little_endian or binary_big_endian");
      sawFormat = true;
    } else if (keyword == "element") {
      PlyElement element;
      long long count = -1;
      if (words.size() != 3 || !parseInteger(words[2].data(), words[2].data() + words[2].size(), count) ||
          count < 0)
        fail(path, line, "header", "malformed element line; expected 'element <name> <non-negative count>'");
      element.name = words[1];
      element.count = static_cast<unsigned long long>(count);
      element.headerLine = line;
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty())
        fail(path, line, "header", "property line before any element line; expected 'element <name> <count>' first");
      PlyProperty property;
      bool ok;
      if (words.size() >= 2 && words[1] == "list") {
        ok = words.size() == 5 && parsePlyType(words[2], property.countType) &&
             parsePlyType(words[3], property.valueType);
        property.isList = true;
        if (ok) property.name = words[4];
        if (ok && !isInteger(property.countType))
          fail(path, line, "header",
               "list property '" + property.name + "' has a floating-point count type; expected an integer type");
      } else {
        ok = words.size() == 3 && parsePlyType(words[1], property.valueType);
        if (ok) property.name = words[2];
      }
      if (!ok)
        fail(path, line, "header",
             "malformed property line; expected 'property <type> <name>' or 'property list <count type> <value type> "
             "<name>' with types char, uchar, short, ushort, int, uint, float, double (or int8 ... float64)");
      header.elements.back().properties.push_back(std::move(property));
    } else {
      if (unknownLines++ == 0) {
        firstUnknownLine = line;
        size_t end = newline;
        while (end > lineStart && (text[end - 1] == '\r' || text[end - 1] == ' ' || text[end - 1] == '\t')) --end;
        size_t begin = lineStart;
        while (begin < end && (text[begin] == ' ' || text[begin] == '\t')) ++begin;
        firstUnknownText = std::string(text.substr(begin, std::min<size_t>(end - begin, 80)));
        if (end - begin > 80) firstUnknownText += "...";
      }
    }
  }
  if (!sawFormat) fail(path, line, "header", "no 'format' line in the header; expected one");
  if (unknownLines > 0)
    warnings.push_back(path + ":" + std::to_string(firstUnknownLine) + ": header line '" + firstUnknownText +
                       "' is no PLY keyword (format, element, property, comment, end_header); read as a comment" +
                       (unknownLines > 1 ? " (as were " + std::to_string(unknownLines - 1) + " more such lines)" : ""));
  header.bodyOffset = pos;
  header.bodyLine = line + 1;
  return header;
}

// Where the vertex and face elements are (-1 when absent) and which optional vertex
// attributes are present.
struct Layout {
  int vertexElement = -1;
  int faceElement = -1;
  bool hasNormals = false;
  bool hasUvs = false;
  bool hasColors = false;
  float colorScale = 1.0f;          // 1/255 for uchar colours, 1/65535 for ushort, 1 for float
  std::string ignoredColorProperty;  // a colour property not read (alpha, or an odd type), for the warning
};

// PLY colours are display (sRGB) values by convention (scanners, MeshLab, Blender write 8-bit
// sRGB); geri's vertex colours are linear, so each channel is decoded (float ones clamped to [0, 1]).
Vec3f linearColor(const float* rgb, float scale) {
  const auto linear = [scale](float c) { return linearFromSrgb(std::clamp(c * scale, 0.0f, 1.0f)); };
  return Vec3f(linear(rgb[0]), linear(rgb[1]), linear(rgb[2]));
}

// Which element and record a value belongs to, to name it when something is wrong. The string
// is only built on failure: the readers go through millions of records.
struct RecordRef {
  const char* elementName;
  unsigned long long index;
  std::string name() const { return std::string(elementName) + " " + std::to_string(index); }
};

constexpr bool kHostIsLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

class BinarySource {
 public:
  BinarySource(std::string_view text, size_t begin, bool littleEndian, const std::string& path)
      : base_(reinterpret_cast<const unsigned char*>(text.data())),
        p_(base_ + begin),
        end_(base_ + text.size()),
        swap_(littleEndian != kHostIsLittleEndian),
        path_(path) {}

  [[noreturn]] void failAt(const RecordRef& record, const std::string& problem) const {
    fail(path_, 0, record.name(), problem + " (at byte offset " + std::to_string(p_ - base_) + ")");
  }

  size_t bytesLeft() const { return size_t(end_ - p_); }

  double value(PlyType type, const RecordRef& record) {
    const size_t size = byteSize(type);
    if (bytesLeft() < size) failTruncated(record);
    const double v = decode(p_, type);
    p_ += size;
    return v;
  }

  void skipValues(PlyType type, unsigned long long count, const RecordRef& record) {
    if (!countFits(count, byteSize(type), bytesLeft())) failTruncated(record);
    p_ += count * byteSize(type);
  }

  unsigned long long listCount(const PlyProperty& property, const RecordRef& record) {
    const double count = value(property.countType, record);
    if (count < 0)
      failAt(record, "list '" + property.name + "' has negative length " + std::to_string((long long)count));
    const auto n = static_cast<unsigned long long>(count);
    // Checked before anyone loops over or allocates for the list.
    if (!countFits(n, byteSize(property.valueType), bytesLeft()))
      failAt(record, "list '" + property.name + "' claims " + std::to_string(n) +
                         " entries, more than the rest of the file holds; the file is truncated or corrupt");
    return n;
  }

  // Records without lists have a fixed size, so an element nobody needs is skipped in one step.
  bool skipFixedSizeElement(const PlyElement& element) {
    if (element.hasLists()) return false;
    if (!countFits(element.count, element.minBinaryBytes(), bytesLeft()))
      failAt(RecordRef{element.name.c_str(), 0},
             "file ends inside the '" + element.name + "' records; expected as many as the header declares "
             "(the file is truncated)");
    p_ += element.count * element.minBinaryBytes();
    return true;
  }

  // Fast paths for the layouts nearly every binary PLY has: vertex records of fixed size, and
  // faces that are nothing but a uchar-counted list of int or uint indices. Each returns false
  // when the element is laid out otherwise, and the generic walk in readBody() takes over.
  bool readFixedSizeVertices(const PlyElement& element, const Layout& layout, PolygonMesh& mesh) {
    if (element.hasLists()) return false;
    struct Field {
      size_t offset;
      PlyType type;
      int slot;
      const std::string* name;
    };
    Field fields[kVertexSlots];
    int fieldCount = 0;
    size_t stride = 0;
    for (const auto& property : element.properties) {
      if (property.role != Role::Skip && fieldCount < kVertexSlots)
        fields[fieldCount++] = {stride, property.valueType, int(property.role) - int(Role::X), &property.name};
      stride += byteSize(property.valueType);
    }
    const RecordRef record{element.name.c_str(), 0};
    if (!countFits(element.count, stride, bytesLeft())) {
      const size_t complete = bytesLeft() / stride;
      p_ += complete * stride;
      failTruncated({record.elementName, complete});
    }
    for (unsigned long long r = 0; r < element.count; ++r) {
      const unsigned char* bytes = p_ + r * stride;
      float attributes[kVertexSlots] = {};  // x y z nx ny nz u v red green blue
      for (int i = 0; i < fieldCount; ++i) {
        const float v = float(decode(bytes + fields[i].offset, fields[i].type));
        if (!std::isfinite(v)) {
          p_ = bytes;
          failAt({record.elementName, r}, "property '" + *fields[i].name +
                                              "' is NaN, infinite or too large for a float; expected a finite number");
        }
        attributes[fields[i].slot] = v;
      }
      mesh.positions.emplace_back(attributes[0], attributes[1], attributes[2]);
      if (layout.hasNormals) mesh.normals.values.emplace_back(attributes[3], attributes[4], attributes[5]);
      if (layout.hasUvs) mesh.uvs.values.emplace_back(attributes[6], attributes[7]);
      if (layout.hasColors) mesh.colors.values.push_back(linearColor(attributes + 8, layout.colorScale));
    }
    p_ += element.count * stride;
    return true;
  }

  bool readSimpleFaces(const PlyElement& element, unsigned long long vertexCount, PolygonMesh& mesh) {
    if (element.properties.size() != 1) return false;
    const PlyProperty& list = element.properties[0];
    if (list.countType != PlyType::UInt8 || (list.valueType != PlyType::Int32 && list.valueType != PlyType::UInt32))
      return false;
    const bool isSigned = list.valueType == PlyType::Int32;
    for (unsigned long long r = 0; r < element.count; ++r) {
      const RecordRef record{element.name.c_str(), r};
      if (p_ == end_) failTruncated(record);
      const unsigned n = *p_;
      if (n == 0) failAt(record, "face has no vertex indices; expected at least one");
      if (size_t(end_ - p_ - 1) < size_t(n) * 4)
        failAt(record, "list '" + list.name + "' claims " + std::to_string(n) +
                           " entries, more than the rest of the file holds; the file is truncated or corrupt");
      const unsigned char* indices = p_ + 1;
      for (unsigned k = 0; k < n; ++k) {
        const uint32_t index = loadBits<uint32_t>(indices + 4 * k);
        if (index >= vertexCount || (isSigned && index >= 0x80000000u))
          failAt(record, "vertex index " +
                             (isSigned ? std::to_string(int32_t(index)) : std::to_string(index)) +
                             " is out of range; expected 0 up to the vertex count " + std::to_string(vertexCount) +
                             " (exclusive)");
        mesh.faceIndices.push_back(index);
      }
      mesh.faceSizes.push_back(n);
      p_ = indices + 4 * n;
    }
    return true;
  }

 private:
  [[noreturn]] void failTruncated(const RecordRef& record) const {
    failAt(record, "file ends inside this record; expected as many records as the header declares "
                   "(the file is truncated)");
  }

  template <class Bits>
  Bits loadBits(const unsigned char* p) const {
    Bits bits;
    std::memcpy(&bits, p, sizeof bits);
    if (swap_) {
      if constexpr (sizeof(Bits) == 2) bits = __builtin_bswap16(bits);
      else if constexpr (sizeof(Bits) == 4) bits = __builtin_bswap32(bits);
      else if constexpr (sizeof(Bits) == 8) bits = __builtin_bswap64(bits);
    }
    return bits;
  }

  template <class T, class Bits>
  T load(const unsigned char* p) const {
    const Bits bits = loadBits<Bits>(p);
    T v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }

  double decode(const unsigned char* p, PlyType type) const {
    switch (type) {
      case PlyType::Int8: return double(static_cast<int8_t>(*p));
      case PlyType::UInt8: return double(*p);
      case PlyType::Int16: return double(load<int16_t, uint16_t>(p));
      case PlyType::UInt16: return double(load<uint16_t, uint16_t>(p));
      case PlyType::Int32: return double(load<int32_t, uint32_t>(p));
      case PlyType::UInt32: return double(load<uint32_t, uint32_t>(p));
      case PlyType::Float32: return double(load<float, uint32_t>(p));
      case PlyType::Float64: return load<double, uint64_t>(p);
    }
    return 0;
  }

  const unsigned char* base_;
  const unsigned char* p_;
  const unsigned char* end_;
  bool swap_;
  const std::string& path_;
};

// PLY ASCII bodies are a stream of whitespace-separated numbers; writers usually put one record
// per line but not all do, so lines only matter for the messages.
class AsciiSource {
 public:
  AsciiSource(std::string_view text, size_t begin, int firstLine, const std::string& path)
      : p_(text.data() + begin), end_(text.data() + text.size()), line_(firstLine), path_(path) {}

  [[noreturn]] void failAt(const RecordRef& record, const std::string& problem) const {
    fail(path_, line_, record.name(), problem);
  }

  size_t bytesLeft() const { return size_t(end_ - p_); }

  double value(PlyType type, const RecordRef& record) {
    const auto [begin, end] = token(record);
    if (isInteger(type)) {
      long long i;
      double v;
      if (parseInteger(begin, end, i)) v = double(i);
      // Some writers print every value as a float ("3.0", "4e+09"); integral ones are fine.
      else if (!parseDouble(begin, end, v) || !std::isfinite(v) || v != std::floor(v))
        failAt(record, "'" + shown(begin, end) + "' is not an integer; expected one (the property type is integral)");
      if (!fitsIntegerType(v, type))
        failAt(record, "'" + shown(begin, end) + "' does not fit the property's type; expected " + integerTypeRange(type));
      return v;
    }
    double v;
    if (!parseDouble(begin, end, v)) failAt(record, "'" + shown(begin, end) + "' is not a number; expected one");
    return v;
  }

  void skipValues(PlyType type, unsigned long long count, const RecordRef& record) {
    for (unsigned long long i = 0; i < count; ++i) value(type, record);
  }

  unsigned long long listCount(const PlyProperty& property, const RecordRef& record) {
    const double count = value(property.countType, record);
    if (count < 0)
      failAt(record, "list '" + property.name + "' has negative length " + std::to_string((long long)count));
    return static_cast<unsigned long long>(count);
  }

  bool skipFixedSizeElement(const PlyElement&) { return false; }

 private:
  std::pair<const char*, const char*> token(const RecordRef& record) {
    for (; p_ < end_; ++p_) {
      if (*p_ == '\n') ++line_;
      else if (*p_ != ' ' && *p_ != '\t' && *p_ != '\r' && *p_ != '\f' && *p_ != '\v') break;
    }
    if (p_ == end_)
      failAt(record, "file ends inside this record; expected as many records as the header declares "
                     "(the file is truncated)");
    const char* begin = p_;
    while (p_ < end_ && *p_ != ' ' && *p_ != '\t' && *p_ != '\r' && *p_ != '\n' && *p_ != '\f' && *p_ != '\v') ++p_;
    return {begin, p_};
  }

  static std::string shown(const char* begin, const char* end) {
    constexpr size_t kMaxShown = 40;
    const size_t n = size_t(end - begin);
    return std::string(begin, n < kMaxShown ? n : kMaxShown) + (n > kMaxShown ? "..." : "");
  }

  const char* p_;
  const char* end_;
  int line_;
  const std::string& path_;
};

PlyProperty* findScalar(PlyElement& element, const char* name) {
  for (auto& p : element.properties)
    if (!p.isList && p.name == name) return &p;
  return nullptr;
}

// Marks the properties the mesh is built from. For a point cloud (`withFaces` false) a face
// element is not looked for: if the file has one, it is stepped over like any other element.
Layout assignRoles(PlyHeader& header, const std::string& path, bool withFaces) {
  Layout layout;
  for (size_t e = 0; e < header.elements.size(); ++e) {
    PlyElement& element = header.elements[e];
    if (element.name == "vertex" || (withFaces && element.name == "face")) {
      int& slot = element.name == "vertex" ? layout.vertexElement : layout.faceElement;
      if (slot >= 0)
        fail(path, element.headerLine, "header", "second '" + element.name + "' element; expected only one");
      slot = int(e);
    }
  }
  if (layout.vertexElement < 0)
    fail(path, 0, "header", "no 'element vertex' in the header; expected vertices with x, y, z properties");
  PlyElement& vertices = header.elements[size_t(layout.vertexElement)];
  if (vertices.count > UINT32_MAX)
    fail(path, vertices.headerLine, "header",
         std::to_string(vertices.count) + " vertices; at most 2^32 - 1 are supported");
  for (const char* name : {"x", "y", "z"}) {
    bool asList = false;
    for (const auto& p : vertices.properties) asList |= p.isList && p.name == name;
    if (!findScalar(vertices, name))
      fail(path, vertices.headerLine, "header",
           std::string("vertex element has ") + (asList ? "a list property '" : "no property '") + name +
               "'; expected scalar properties x, y and z");
  }
  findScalar(vertices, "x")->role = Role::X;
  findScalar(vertices, "y")->role = Role::Y;
  findScalar(vertices, "z")->role = Role::Z;

  PlyProperty* nx = findScalar(vertices, "nx");
  PlyProperty* ny = findScalar(vertices, "ny");
  PlyProperty* nz = findScalar(vertices, "nz");
  if (nx && ny && nz) {
    nx->role = Role::NormalX;
    ny->role = Role::NormalY;
    nz->role = Role::NormalZ;
    layout.hasNormals = true;
  }
  static const char* const kUvNames[][2] = {{"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
  for (const auto& names : kUvNames) {
    PlyProperty* u = findScalar(vertices, names[0]);
    PlyProperty* v = findScalar(vertices, names[1]);
    if (u && v) {
      u->role = Role::U;
      v->role = Role::V;
      layout.hasUvs = true;
      break;
    }
  }
  // Colours: red green blue (diffuse_red … in older Stanford files), all three of one type.
  static const char* const kColorNames[][3] = {{"red", "green", "blue"}, {"diffuse_red", "diffuse_green", "diffuse_blue"}};
  for (const auto& names : kColorNames) {
    PlyProperty* rgb[3] = {findScalar(vertices, names[0]), findScalar(vertices, names[1]), findScalar(vertices, names[2])};
    if (!rgb[0] || !rgb[1] || !rgb[2]) continue;
    const PlyType type = rgb[0]->valueType;
    const bool sameType = rgb[1]->valueType == type && rgb[2]->valueType == type;
    const bool known = type == PlyType::UInt8 || type == PlyType::UInt16 || !isInteger(type);
    if (!sameType || !known) {
      layout.ignoredColorProperty = names[0];
      break;
    }
    rgb[0]->role = Role::Red;
    rgb[1]->role = Role::Green;
    rgb[2]->role = Role::Blue;
    layout.hasColors = true;
    layout.colorScale = type == PlyType::UInt8 ? 1.0f / 255.0f : type == PlyType::UInt16 ? 1.0f / 65535.0f : 1.0f;
    break;
  }
  if (layout.hasColors && layout.ignoredColorProperty.empty())
    for (const char* alpha : {"alpha", "diffuse_alpha"})
      if (findScalar(vertices, alpha)) layout.ignoredColorProperty = alpha;

  if (!withFaces) return layout;
  if (layout.faceElement < 0)
    fail(path, 0, "header", "no 'element face' in the header; expected faces (a point cloud is not a surface)");
  PlyElement& faces = header.elements[size_t(layout.faceElement)];
  PlyProperty* indices = nullptr;
  for (auto& p : faces.properties)
    if (p.name == "vertex_indices" || p.name == "vertex_index") {
      indices = &p;
      break;
    }
  if (!indices || !indices->isList)
    fail(path, faces.headerLine, "header",
         indices ? "face property '" + indices->name + "' is a scalar; expected a list of vertex indices"
                 : "face element has no 'vertex_indices' (or 'vertex_index') list property; expected one");
  if (!isInteger(indices->valueType))
    fail(path, faces.headerLine, "header",
         "face property '" + indices->name + "' holds floating-point values; expected an integer type");
  indices->role = Role::FaceIndices;
  if (faces.count > UINT32_MAX)
    fail(path, faces.headerLine, "header", std::to_string(faces.count) + " faces; at most 2^32 - 1 are supported");
  return layout;
}

// Rejects counts the body cannot possibly hold before anything is allocated for them.
void checkCountsAgainstFileSize(const PlyHeader& header, size_t bodyBytes, const std::string& path) {
  unsigned long long needed = 0;
  for (const auto& element : header.elements) {
    // An ASCII value takes at least one character and one separator (the last may lack one).
    const unsigned long long perRecord = header.format == PlyFormat::Ascii
                                             ? 2ull * element.properties.size()
                                             : element.minBinaryBytes();
    const unsigned long long available = bodyBytes + 1;
    if (!countFits(element.count, perRecord, available) || needed + element.count * perRecord > available)
      fail(path, element.headerLine, "header",
           "header declares " + std::to_string(element.count) + " '" + element.name +
               "' records, more than the " + std::to_string(bodyBytes) +
               " bytes after the header can hold; the file is truncated or the count is wrong");
    needed += element.count * perRecord;
  }
}

template <class Source>
void readBody(Source& source, const PlyHeader& header, const Layout& layout, PolygonMesh& mesh) {
  const unsigned long long vertexCount = header.elements[size_t(layout.vertexElement)].count;
  reserveForFilling(mesh.positions, size_t(vertexCount));
  if (layout.hasNormals) reserveForFilling(mesh.normals.values, size_t(vertexCount));
  if (layout.hasUvs) reserveForFilling(mesh.uvs.values, size_t(vertexCount));
  if (layout.hasColors) reserveForFilling(mesh.colors.values, size_t(vertexCount));
  const unsigned long long faceCount =
      layout.faceElement < 0 ? 0 : header.elements[size_t(layout.faceElement)].count;
  reserveForFilling(mesh.faceSizes, size_t(faceCount));
  // A guess at the corner count, capped by what the file could hold.
  reserveForFilling(mesh.faceIndices, size_t(std::min<unsigned long long>(faceCount * 3, source.bytesLeft())));

  for (size_t e = 0; e < header.elements.size(); ++e) {
    const PlyElement& element = header.elements[e];
    const bool isVertex = int(e) == layout.vertexElement;
    const bool isFace = int(e) == layout.faceElement;
    if (element.properties.empty()) continue;
    if (!isVertex && !isFace && source.skipFixedSizeElement(element)) continue;
    if constexpr (std::is_same_v<Source, BinarySource>) {
      if (isVertex && source.readFixedSizeVertices(element, layout, mesh)) continue;
      if (isFace && source.readSimpleFaces(element, vertexCount, mesh)) continue;
    }
    RecordRef record{element.name.c_str(), 0};
    for (unsigned long long r = 0; r < element.count; ++r) {
      record.index = r;
      float attributes[kVertexSlots] = {};  // x y z nx ny nz u v red green blue
      for (const PlyProperty& property : element.properties) {
        if (!property.isList) {
          if (property.role == Role::Skip) {
            source.skipValues(property.valueType, 1, record);
            continue;
          }
          const double v = source.value(property.valueType, record);
          const int slot = int(property.role) - int(Role::X);
          if (!std::isfinite(float(v)))
            source.failAt(record, "property '" + property.name + "' is NaN, infinite or too large for a float; "
                                  "expected a finite number");
          attributes[slot] = float(v);
          continue;
        }
        const unsigned long long n = source.listCount(property, record);
        if (property.role != Role::FaceIndices) {
          source.skipValues(property.valueType, n, record);
          continue;
        }
        if (n == 0) source.failAt(record, "face has no vertex indices; expected at least one");
        for (unsigned long long k = 0; k < n; ++k) {
          const double index = source.value(property.valueType, record);
          if (index < 0 || index >= double(vertexCount))
            source.failAt(record, "vertex index " + std::to_string((long long)index) +
                                      " is out of range; expected 0 up to the vertex count " +
                                      std::to_string(vertexCount) + " (exclusive)");
          mesh.faceIndices.push_back(uint32_t(index));
        }
        mesh.faceSizes.push_back(uint32_t(n));
      }
      if (isVertex) {
        mesh.positions.emplace_back(attributes[0], attributes[1], attributes[2]);
        if (layout.hasNormals) mesh.normals.values.emplace_back(attributes[3], attributes[4], attributes[5]);
        if (layout.hasUvs) mesh.uvs.values.emplace_back(attributes[6], attributes[7]);
        if (layout.hasColors) mesh.colors.values.push_back(linearColor(attributes + 8, layout.colorScale));
      }
    }
  }
}

}  // namespace

namespace {

PolygonMesh readPlyFile(const std::string& path, bool withFaces, MeshReadWarnings& warnings) {
  const FileBytes file(path);
  const std::string_view text = file.view();
  PlyHeader header = parseHeader(text, path, warnings);
  const Layout layout = assignRoles(header, path, withFaces);
  checkCountsAgainstFileSize(header, text.size() - header.bodyOffset, path);

  PolygonMesh mesh;
  if (header.format == PlyFormat::Ascii) {
    AsciiSource source(text, header.bodyOffset, header.bodyLine, path);
    readBody(source, header, layout, mesh);
  } else {
    BinarySource source(text, header.bodyOffset, header.format == PlyFormat::BinaryLittleEndian, path);
    readBody(source, header, layout, mesh);
  }
  if (!layout.ignoredColorProperty.empty())
    warnings.push_back(path + ": vertex property '" + layout.ignoredColorProperty +
                       (layout.hasColors ? "' is ignored; vertex colours are read as RGB"
                                         : "' and its fellow colour channels are ignored; expected red, green and "
                                           "blue all uchar, all ushort or all float"));
  return mesh;
}

}  // namespace

PolygonMesh readPly(const std::string& path, MeshReadWarnings& warnings) { return readPlyFile(path, true, warnings); }

PointCloud readPlyPoints(const std::string& path) {
  MeshReadWarnings dropped;  // point clouds have no warnings channel
  PolygonMesh vertices = readPlyFile(path, false, dropped);
  PointCloud cloud;
  cloud.positions = std::move(vertices.positions);
  cloud.normals = std::move(vertices.normals.values);
  return cloud;
}

}  // namespace geri::meshio
