// Wavefront OBJ (+ MTL) through tinyobjloader, which parses leniently: it keeps out-of-range and
// unresolvable relative indices as they come (positive ones with only a vague warning, negative
// ones silently), reports a missing MTL file only as a warning, and stores face sizes in a byte.
// Everything it lets through is checked here before it becomes an index into anything.
#include "readers.h"

#include "geri/core/srgb.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace geri::meshio {

namespace {

// Calls visit(line number, first non-blank character, end of line) for each line of `text`
// until it returns true.
template <class Visit>
void forEachLine(std::string_view text, Visit visit) {
  size_t pos = 0;
  for (int line = 1; pos < text.size(); ++line) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    size_t p = pos;
    while (p < end && (text[p] == ' ' || text[p] == '\t')) ++p;
    if (visit(line, p, end)) return;
    pos = end + 1;
  }
}

// Calls `visit(line, argumentCount)` for every OBJ statement starting with `keyword`, in file
// order, until it returns true. Only used to word errors, so it re-reads the file rather than
// slowing down the good path.
template <class Visit>
void scanStatements(const std::string& path, const char* keyword, Visit visit) {
  std::unique_ptr<FileBytes> file;
  try {
    file = std::make_unique<FileBytes>(path);
  } catch (const InputError&) {
    return;
  }
  const std::string_view text = file->view();
  const size_t keywordLength = std::strlen(keyword);
  forEachLine(text, [&](int line, size_t p, size_t end) {
    if (end - p > keywordLength && text.compare(p, keywordLength, keyword) == 0 &&
        (text[p + keywordLength] == ' ' || text[p + keywordLength] == '\t')) {
      size_t arguments = 0;
      bool inArgument = false;
      for (size_t q = p + keywordLength; q < end; ++q) {
        const bool blank = std::isspace(static_cast<unsigned char>(text[q])) != 0;
        if (!blank && !inArgument) ++arguments;
        inArgument = !blank;
      }
      return visit(line, arguments);
    }
    return false;
  });
}

// The line of the `ordinal`-th (0-based) statement starting with `keyword`, or 0. Faces with
// fewer than three vertices are not counted because tinyobjloader drops them.
int lineOfStatement(const std::string& path, const char* keyword, size_t ordinal) {
  const bool isFace = std::strcmp(keyword, "f") == 0;
  size_t seen = 0;
  int found = 0;
  scanStatements(path, keyword, [&](int line, size_t arguments) {
    if (isFace && arguments < 3) return false;
    if (seen++ != ordinal) return false;
    found = line;
    return true;
  });
  return found;
}

// tinyobjloader's messages say "line N." somewhere; pull the number out for SourceLocation.
int lineNumberIn(const std::string& message) {
  const size_t at = message.find("line ");
  if (at == std::string::npos) return 0;
  int line = 0;
  for (size_t i = at + 5; i < message.size() && std::isdigit(static_cast<unsigned char>(message[i])); ++i)
    line = line * 10 + (message[i] - '0');
  return line;
}

std::string trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

// The MTL file named in tinyobjloader's first "Material file [ name ] not found" warning, or ""
// when every 'mtllib' line found one of its files ("Failed to load material file(s)" is its
// word for a line none of whose files exists).
std::string missingMaterialFile(const std::string& warnings) {
  if (warnings.find("Failed to load material file") == std::string::npos) return "";
  const char* const kMarker = "Material file [ ";
  const size_t at = warnings.find(kMarker);
  if (at == std::string::npos) return "";
  const size_t begin = at + std::strlen(kMarker);
  const size_t end = warnings.find(" ]", begin);
  return end == std::string::npos ? "" : warnings.substr(begin, end - begin);
}

// The names of tinyobjloader's "material [ 'name' ] not found in .mtl" warnings (a 'usemtl' of a
// name no MTL defines; its faces get material id -1), each once, in file order.
std::vector<std::string> undefinedMaterialNames(const std::string& warnings) {
  const char* const kMarker = "material [ '";
  std::vector<std::string> names;
  for (size_t at = warnings.find(kMarker); at != std::string::npos; at = warnings.find(kMarker, at + 1)) {
    const size_t begin = at + std::strlen(kMarker);
    const size_t end = warnings.find("' ] not found", begin);
    if (end == std::string::npos) break;
    std::string name = warnings.substr(begin, end - begin);
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(std::move(name));
  }
  return names;
}

// The corner count of every face ('f' line of at least three vertices) in file order, which is
// the order of tinyobjloader's shapes and their faces; for files with faces of more than 255
// corners, whose counts tinyobjloader keeps in a byte.
std::vector<uint32_t> faceSizesInFile(const std::string& path) {
  const FileBytes file(path);
  const std::string_view text = file.view();
  std::vector<uint32_t> sizes;
  forEachLine(text, [&](int, size_t p, size_t end) {
    if (p + 1 < end && text[p] == 'f' && (text[p + 1] == ' ' || text[p + 1] == '\t')) {
      uint32_t arguments = 0;
      bool inArgument = false;
      for (size_t q = p + 1; q < end && text[q] != '#'; ++q) {
        const bool blank = std::isspace(static_cast<unsigned char>(text[q])) != 0;
        if (!blank && !inArgument) ++arguments;
        inArgument = !blank;
      }
      if (arguments >= 3) sizes.push_back(arguments);
    }
    return false;
  });
  return sizes;
}

int lineOfMtllib(const std::string& path, const std::string& library) {
  std::unique_ptr<FileBytes> file;
  try {
    file = std::make_unique<FileBytes>(path);
  } catch (const InputError&) {
    return 0;
  }
  const std::string_view text = file->view();
  size_t pos = 0;
  for (int line = 1; pos < text.size(); ++line) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view content = text.substr(pos, end - pos);
    if (content.find("mtllib") != std::string_view::npos && content.find(library) != std::string_view::npos) return line;
    pos = end + 1;
  }
  return 0;
}

Vec3f flatNormal(const std::vector<Vec3f>& positions, const uint32_t* corners, uint32_t size) {
  Vec3f sum(0.0f);  // Newell's method: fine for non-planar and concave polygons
  for (uint32_t i = 0; i < size; ++i) sum += cross(positions[corners[i]], positions[corners[(i + 1) % size]]);
  const float len = length(sum);
  return len > 0.0f && std::isfinite(len) ? sum / len : Vec3f(0.0f, 0.0f, 1.0f);
}

}  // namespace

// What tinyobjloader lets through silently, caught in one pass over the file before it becomes
// a wrong or empty mesh: "nan", "inf" and other words in a coordinate (read as 0), faces of
// fewer than three vertices (dropped), and NUL bytes, which mean UTF-16 text or binary data
// (read as no statements at all).
void rejectWhatTinyobjloaderIgnores(const std::string& path) {
  const FileBytes file(path);
  const std::string_view text = file.view();
  const size_t nul = text.find('\0');
  if (nul != std::string_view::npos) {
    const bool utf16 = text.size() >= 2 && ((text[0] == '\xFF' && text[1] == '\xFE') || (text[0] == '\xFE' && text[1] == '\xFF'));
    fail(path, 1 + int(std::count(text.begin(), text.begin() + std::ptrdiff_t(nul), '\n')), "",
         std::string(utf16 ? "the file is UTF-16 text" : "the file holds a NUL byte at offset " + std::to_string(nul) +
                                                            " (binary data or UTF-16 text)") +
             "; expected OBJ text in ASCII or UTF-8");
  }
  forEachLine(text, [&](int line, size_t p, size_t end) {
    if (p + 1 < end && text[p] == 'f' && (text[p + 1] == ' ' || text[p + 1] == '\t')) {
      size_t arguments = 0;
      bool inArgument = false;
      for (size_t q = p + 1; q < end && text[q] != '#'; ++q) {
        const bool blank = std::isspace(static_cast<unsigned char>(text[q])) != 0;
        if (!blank && !inArgument) ++arguments;
        inArgument = !blank;
      }
      if (arguments < 3)
        fail(path, line, "f statement",
             "face has " + std::to_string(arguments) + (arguments == 1 ? " vertex" : " vertices") +
                 "; expected at least three (or is the file truncated?)");
      return false;
    }
    if (p >= end || text[p] != 'v') return false;
    size_t q = p + 1;
    if (q < end && (text[q] == 'n' || text[q] == 't' || text[q] == 'p')) ++q;
    if (q >= end || (text[q] != ' ' && text[q] != '\t')) return false;
    for (size_t c = q; c < end; ++c) {
      const char ch = text[c];
      if (std::isdigit(static_cast<unsigned char>(ch)) || ch == ' ' || ch == '\t' || ch == '\r' || ch == '.' ||
          ch == '-' || ch == '+' || ch == 'e' || ch == 'E')
        continue;
      if (ch == '#') break;
      size_t wordStart = c, wordEnd = c;
      while (wordStart > q && !std::isspace(static_cast<unsigned char>(text[wordStart - 1]))) --wordStart;
      while (wordEnd < end && !std::isspace(static_cast<unsigned char>(text[wordEnd]))) ++wordEnd;
      fail(path, line, std::string(text.substr(p, q - p)) + " statement",
           "\"" + std::string(text.substr(wordStart, wordEnd - wordStart)) +
               "\" is not a finite number; expected finite coordinates");
    }
    return false;
  });
}

namespace {

// The file through tinyobjloader, after the checks it does not make; its errors as InputErrors.
void parseObjFile(const std::string& path, const tinyobj::ObjReaderConfig& config, tinyobj::ObjReader& reader) {
  rejectWhatTinyobjloaderIgnores(path);
  if (!reader.ParseFromFile(path, config)) {
    const std::string message = trimmed(reader.Error());
    fail(path, lineNumberIn(message), "",
         (message.empty() ? std::string("tinyobjloader could not parse the file") : message) +
             "; expected valid OBJ statements with 1-based (or negative, relative) indices");
  }
  if (!reader.Error().empty()) fail(path, lineNumberIn(reader.Error()), "", trimmed(reader.Error()));
}

std::vector<Vec3f> checkedPositions(const std::string& path, const tinyobj::attrib_t& attrib) {
  const size_t positionCount = attrib.vertices.size() / 3;
  std::vector<Vec3f> positions(positionCount);
  for (size_t v = 0; v < positionCount; ++v) {
    const Vec3f p(float(attrib.vertices[3 * v]), float(attrib.vertices[3 * v + 1]), float(attrib.vertices[3 * v + 2]));
    if (!isFinite(p))
      fail(path, lineOfStatement(path, "v", v), "vertex " + std::to_string(v),
           "coordinate is infinite or too large for a float; expected finite numbers");
    positions[v] = p;
  }
  return positions;
}

// The `v x y z r g b` extension (tinyobjloader keeps the colours only when every 'v' has them),
// as linear RGB. The values are display colours, taken as sRGB and decoded; files whose values
// exceed 1 were written on a 0–255 scale (as some scanners do) and are scaled down first.
std::vector<Vec3f> vertexColors(const tinyobj::attrib_t& attrib, size_t positionCount) {
  std::vector<Vec3f> colors;
  if (attrib.colors.size() != 3 * positionCount || positionCount == 0) return colors;
  double largest = 0;
  for (double c : attrib.colors) largest = std::max(largest, c);
  const double scale = largest > 1.0 ? 1.0 / 255.0 : 1.0;
  const auto linear = [&](double c) { return linearFromSrgb(float(std::clamp(c * scale, 0.0, 1.0))); };
  colors.resize(positionCount);
  for (size_t v = 0; v < positionCount; ++v)
    colors[v] = Vec3f(linear(attrib.colors[3 * v]), linear(attrib.colors[3 * v + 1]), linear(attrib.colors[3 * v + 2]));
  return colors;
}

}  // namespace

PointCloud readObjPoints(const std::string& path) {
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  parseObjFile(path, config, reader);
  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  PointCloud cloud;
  cloud.positions = checkedPositions(path, attrib);
  const size_t normalCount = attrib.normals.size() / 3;
  if (normalCount > 0 && normalCount != cloud.positions.size())
    fail(path, lineOfStatement(path, "vn", std::min(normalCount, cloud.positions.size())), "vn statement",
         std::to_string(normalCount) + " normals ('vn' lines) for " + std::to_string(cloud.positions.size()) +
             " points ('v' lines); expected one normal per point, in the same order, or none");
  cloud.normals.resize(normalCount);
  for (size_t n = 0; n < normalCount; ++n)
    cloud.normals[n] = Vec3f(float(attrib.normals[3 * n]), float(attrib.normals[3 * n + 1]),
                             float(attrib.normals[3 * n + 2]));
  return cloud;
}

PolygonMesh readObj(const std::string& path, MeshReadWarnings& warnings) {
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  const std::filesystem::path directory = std::filesystem::path(path).parent_path();
  config.mtl_search_path = directory.empty() ? "." : directory.string();

  tinyobj::ObjReader reader;
  parseObjFile(path, config, reader);
  // A missing MTL file or a 'usemtl' of an undefined name leaves faces without a material
  // (id -1), as a mesh without MTL has: the scene object's own material then applies.
  const std::string missingLibrary = missingMaterialFile(reader.Warning());
  if (!missingLibrary.empty()) {
    const int line = lineOfMtllib(path, missingLibrary);
    warnings.push_back(path + (line ? ":" + std::to_string(line) : std::string()) + ": material library '" +
                       missingLibrary + "' not found (looked in '" + config.mtl_search_path +
                       "'); its materials are left out, the faces take the object's material");
  } else if (const std::vector<std::string> undefined = undefinedMaterialNames(reader.Warning()); !undefined.empty()) {
    std::string names;
    for (const std::string& name : undefined) names += (names.empty() ? "'" : ", '") + name + "'";
    warnings.push_back(path + ": usemtl of " + (undefined.size() == 1 ? "material " : "materials ") + names +
                       ", which no MTL file defines; those faces take the object's material");
  }

  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  PolygonMesh mesh;

  mesh.positions = checkedPositions(path, attrib);
  const size_t positionCount = mesh.positions.size();
  const size_t normalCount = attrib.normals.size() / 3;
  mesh.normals.values.resize(normalCount);
  for (size_t n = 0; n < normalCount; ++n)
    mesh.normals.values[n] = Vec3f(float(attrib.normals[3 * n]), float(attrib.normals[3 * n + 1]),
                                   float(attrib.normals[3 * n + 2]));
  const size_t uvCount = attrib.texcoords.size() / 2;
  mesh.uvs.values.resize(uvCount);
  for (size_t t = 0; t < uvCount; ++t)
    mesh.uvs.values[t] = Vec2f(float(attrib.texcoords[2 * t]), float(attrib.texcoords[2 * t + 1]));
  mesh.colors.values = vertexColors(attrib, positionCount);

  for (const auto& m : reader.GetMaterials()) {
    MeshMaterial material;
    material.name = m.name;
    material.ka = Vec3f(float(m.ambient[0]), float(m.ambient[1]), float(m.ambient[2]));
    material.kd = Vec3f(float(m.diffuse[0]), float(m.diffuse[1]), float(m.diffuse[2]));
    material.ks = Vec3f(float(m.specular[0]), float(m.specular[1]), float(m.specular[2]));
    material.shininess = float(m.shininess);
    material.emission = Vec3f(float(m.emission[0]), float(m.emission[1]), float(m.emission[2]));
    mesh.materials.push_back(std::move(material));
  }
  const int materialCount = int(mesh.materials.size());

  size_t cornerTotal = 0, faceTotal = 0, declaredCorners = 0;
  for (const auto& shape : reader.GetShapes()) {
    cornerTotal += shape.mesh.indices.size();
    faceTotal += shape.mesh.num_face_vertices.size();
    for (unsigned char size : shape.mesh.num_face_vertices) declaredCorners += size;
    if (shape.mesh.material_ids.size() != shape.mesh.num_face_vertices.size())
      fail(path, 0, "", "tinyobjloader returned " + std::to_string(shape.mesh.material_ids.size()) +
                            " face materials for " + std::to_string(shape.mesh.num_face_vertices.size()) +
                            " faces; expected one per face");
  }
  mesh.faceIndices.reserve(cornerTotal);
  // tinyobjloader keeps each face's corner count in a byte (modulo 256) but all its corners: the
  // counts only add up when no face has more than 255. Otherwise the counts come from the
  // file's 'f' lines, accepted only when they agree with tinyobjloader's on every face (equal
  // modulo 256, the same number of faces, the same corner total).
  std::vector<uint32_t> largeFaceSizes;
  if (declaredCorners != cornerTotal) {
    largeFaceSizes = faceSizesInFile(path);
    size_t fileCorners = 0, face = 0;
    for (const uint32_t size : largeFaceSizes) fileCorners += size;
    bool agree = largeFaceSizes.size() == faceTotal;
    for (const auto& shape : reader.GetShapes())
      for (size_t f = 0; agree && f < shape.mesh.num_face_vertices.size(); ++f, ++face)
        agree = (largeFaceSizes[face] & 0xFF) == shape.mesh.num_face_vertices[f];
    if (!agree || fileCorners != cornerTotal)
      fail(path, 0, "f statements",
           "the faces' corner counts in the file (" + std::to_string(largeFaceSizes.size()) + " faces, " +
               std::to_string(fileCorners) + " corners) disagree with what tinyobjloader read (" +
               std::to_string(faceTotal) + " faces, " + std::to_string(cornerTotal) +
               " corners); expected one 'f' line per face, its vertices separated by blanks");
  }

  // Corners without a normal (or uv) while others have one are marked kMissing and filled in
  // below, so that the attribute stays one-per-corner as PolygonMesh requires.
  constexpr uint32_t kMissing = UINT32_MAX;
  std::vector<uint32_t> normalIndices, uvIndices;
  normalIndices.reserve(normalCount ? cornerTotal : 0);
  uvIndices.reserve(uvCount ? cornerTotal : 0);
  bool anyNormalMissing = false, anyUvMissing = false, anyNormalGiven = false, anyUvGiven = false;

  size_t face = 0;
  for (const auto& shape : reader.GetShapes()) {
    const tinyobj::mesh_t& m = shape.mesh;
    size_t corner = 0;
    for (size_t f = 0; f < m.num_face_vertices.size(); ++f, ++face) {
      const uint32_t size = largeFaceSizes.empty() ? m.num_face_vertices[f] : largeFaceSizes[face];
      const auto where = [&] { return "face " + std::to_string(face); };
      for (uint32_t k = 0; k < size; ++k, ++corner) {
        const tinyobj::index_t& index = m.indices[corner];
        if (index.vertex_index < 0 || size_t(index.vertex_index) >= positionCount)
          fail(path, lineOfStatement(path, "f", face), where(),
               index.vertex_index < 0
                   ? "a relative (negative) vertex index reaches before the first 'v'; expected -1 .. -(vertices so far)"
                   : "vertex index " + std::to_string(index.vertex_index + 1) + " is out of range; the file has " +
                         std::to_string(positionCount) + " vertices ('v' lines), indices are 1-based");
        mesh.faceIndices.push_back(uint32_t(index.vertex_index));

        // tinyobjloader uses -1 for "no index"; anything else out of range is the file's fault.
        const auto attributeIndex = [&](int value, size_t count, const char* what, const char* statement,
                                        std::vector<uint32_t>& out, bool& missing, bool& given) {
          if (value == -1) {
            if (count > 0) {
              out.push_back(kMissing);
              missing = true;
            }
            return;
          }
          if (value < 0 || size_t(value) >= count)
            fail(path, lineOfStatement(path, "f", face), where(),
                 std::string(what) + " index " + (value < 0 ? "(relative) " : std::to_string(value + 1) + " ") +
                     "is out of range; the file has " + std::to_string(count) + " '" + statement + "' lines");
          out.push_back(uint32_t(value));
          given = true;
        };
        attributeIndex(index.normal_index, normalCount, "normal", "vn", normalIndices, anyNormalMissing,
                       anyNormalGiven);
        attributeIndex(index.texcoord_index, uvCount, "texture coordinate", "vt", uvIndices, anyUvMissing, anyUvGiven);
      }
      mesh.faceSizes.push_back(size);
      const int material = m.material_ids[f];
      if (material < -1 || material >= materialCount)
        fail(path, lineOfStatement(path, "f", face), where(),
             "material id " + std::to_string(material) + " is out of range; expected -1 or below " +
                 std::to_string(materialCount));
      if (materialCount > 0) mesh.faceMaterials.push_back(material);
    }
  }

  // A file that has 'vn' (or 'vt') lines no face refers to has no normals (uvs) at all.
  if (!anyNormalGiven) normalIndices.clear();
  if (!anyUvGiven) uvIndices.clear();
  if (anyNormalGiven && anyNormalMissing) {
    // Faces that came without normals get their flat normal, appended as new values.
    size_t corner = 0;
    for (size_t f = 0; f < mesh.faceSizes.size(); ++f) {
      const uint32_t size = mesh.faceSizes[f];
      bool needsFlat = false;
      for (uint32_t k = 0; k < size; ++k) needsFlat |= normalIndices[corner + k] == kMissing;
      if (needsFlat) {
        const auto flatIndex = uint32_t(mesh.normals.values.size());
        mesh.normals.values.push_back(flatNormal(mesh.positions, mesh.faceIndices.data() + corner, size));
        for (uint32_t k = 0; k < size; ++k)
          if (normalIndices[corner + k] == kMissing) normalIndices[corner + k] = flatIndex;
      }
      corner += size;
    }
  }
  if (anyUvGiven && anyUvMissing) {
    const auto zeroIndex = uint32_t(mesh.uvs.values.size());
    mesh.uvs.values.emplace_back(0.0f, 0.0f);
    for (uint32_t& i : uvIndices)
      if (i == kMissing) i = zeroIndex;
  }

  // Attributes nothing refers to are dropped: an empty index list would make them per-vertex.
  if (normalIndices.empty()) mesh.normals.clear();
  else mesh.normals.indices = std::move(normalIndices);
  if (uvIndices.empty()) mesh.uvs.clear();
  else mesh.uvs.indices = std::move(uvIndices);
  return mesh;
}

}  // namespace geri::meshio
