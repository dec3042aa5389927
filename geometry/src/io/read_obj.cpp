// Wavefront OBJ (+ MTL). geri's own parser (obj_parse.cpp) reads the statements in parallel; a
// file holding what it leaves to tinyobjloader (rare: mostly broken files) is read by
// tinyobjloader as before, after a pass of geri's checks. Both give the same statements, and MTL
// files are read by tinyobjloader either way. tinyobjloader parses leniently: it keeps
// out-of-range and unresolvable relative indices as they come (positive ones with only a vague
// warning, negative ones silently), reports a missing MTL file only as a warning, and stores face
// sizes in a byte. Everything either parser lets through is checked here, in one place, before
// it becomes an index into anything.
#include "readers.h"

#include "obj_parse.h"

#include "geri/core/srgb.h"

#include <tiny_obj_loader.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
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

// What tinyobjloader lets through silently, caught in one pass over the file before it becomes
// a wrong or empty mesh: "nan", "inf" and other words in a coordinate (read as 0), faces of
// fewer than three vertices (dropped), and NUL bytes, which mean UTF-16 text or binary data
// (read as no statements at all). geri's parser declines all of these, so they reach this pass.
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

// What either parser read, in the form the checks below take: the statements, the MTL
// materials with each face's index into them (-1 for none), and tinyobjloader's warnings about
// materials in its own words, which missingMaterialFile() and undefinedMaterialNames() read.
struct ObjContent {
  ObjStatements statements;
  std::vector<tinyobj::material_t> materials;
  std::vector<int32_t> faceMaterials;
  std::string materialWarnings;
  // What only the tinyobjloader path finds wrong with its faces, thrown after the positions'
  // check, where it always was.
  std::optional<InputError> faceError;
};

// ---- tinyobjloader's path -----------------------------------------------------------------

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

// The path every file took before geri had a parser of its own. `searchPath` empty: the MTL
// files are looked for where tinyobjloader looks by default (the point clouds' reading, which
// uses no materials).
ObjContent readThroughTinyobjloader(const std::string& path, const std::string& searchPath) {
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  config.mtl_search_path = searchPath;
  tinyobj::ObjReader reader;
  parseObjFile(path, config, reader);

  ObjContent content;
  content.materialWarnings = reader.Warning();
  content.materials = reader.GetMaterials();
  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  ObjStatements& statements = content.statements;
  const auto vec3s = [](const std::vector<tinyobj::real_t>& values) {
    std::vector<Vec3f> out(values.size() / 3);
    for (size_t i = 0; i < out.size(); ++i) out[i] = Vec3f(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
    return out;
  };
  statements.positions = vec3s(attrib.vertices);
  statements.normals = vec3s(attrib.normals);
  statements.colors = vec3s(attrib.colors);
  statements.texcoords.resize(attrib.texcoords.size() / 2);
  for (size_t t = 0; t < statements.texcoords.size(); ++t)
    statements.texcoords[t] = Vec2f(attrib.texcoords[2 * t], attrib.texcoords[2 * t + 1]);

  size_t cornerTotal = 0, faceTotal = 0, declaredCorners = 0;
  for (const auto& shape : reader.GetShapes()) {
    cornerTotal += shape.mesh.indices.size();
    faceTotal += shape.mesh.num_face_vertices.size();
    for (unsigned char size : shape.mesh.num_face_vertices) declaredCorners += size;
    if (shape.mesh.material_ids.size() != shape.mesh.num_face_vertices.size() && !content.faceError)
      content.faceError = InputError(SourceLocation{path, 0, 0, ""},
                                     "tinyobjloader returned " + std::to_string(shape.mesh.material_ids.size()) +
                                         " face materials for " + std::to_string(shape.mesh.num_face_vertices.size()) +
                                         " faces; expected one per face");
  }
  if (content.faceError) return content;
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
    if (!agree || fileCorners != cornerTotal) {
      content.faceError = InputError(
          SourceLocation{path, 0, 0, "f statements"},
          "the faces' corner counts in the file (" + std::to_string(largeFaceSizes.size()) + " faces, " +
              std::to_string(fileCorners) + " corners) disagree with what tinyobjloader read (" +
              std::to_string(faceTotal) + " faces, " + std::to_string(cornerTotal) +
              " corners); expected one 'f' line per face, its vertices separated by blanks");
      return content;
    }
  }

  statements.vertexIndices.reserve(cornerTotal);
  statements.texcoordIndices.reserve(cornerTotal);
  statements.normalIndices.reserve(cornerTotal);
  statements.faceSizes.reserve(faceTotal);
  content.faceMaterials.reserve(faceTotal);
  for (const auto& shape : reader.GetShapes()) {
    const tinyobj::mesh_t& m = shape.mesh;
    for (size_t f = 0; f < m.num_face_vertices.size(); ++f) {
      statements.faceSizes.push_back(largeFaceSizes.empty() ? m.num_face_vertices[f]
                                                            : largeFaceSizes[statements.faceSizes.size()]);
      content.faceMaterials.push_back(m.material_ids[f]);
    }
    // tinyobjloader's -1 for "no index" is kObjNoIndex's bit pattern.
    for (const tinyobj::index_t& index : m.indices) {
      statements.vertexIndices.push_back(uint32_t(index.vertex_index));
      statements.texcoordIndices.push_back(uint32_t(index.texcoord_index));
      statements.normalIndices.push_back(uint32_t(index.normal_index));
    }
  }
  return content;
}

// ---- geri's path --------------------------------------------------------------------------

// The file names of an 'mtllib' line as tinyobjloader splits them: at spaces (a backslash keeps
// the character after it, a space too, in the name), empty names dropped except the last, which
// is kept even when empty.
std::vector<std::string> libraryNames(const std::string& argument) {
  std::vector<std::string> names(1);
  for (size_t i = 0; i < argument.size(); ++i) {
    if (argument[i] == '\\' && i + 1 < argument.size()) {
      names.back() += argument[++i];
    } else if (argument[i] == '\\') {
      // a last backslash escapes nothing and is dropped
    } else if (argument[i] == ' ') {
      if (!names.back().empty()) names.emplace_back();
    } else {
      names.back() += argument[i];
    }
  }
  return names;
}

// The 'mtllib' and 'usemtl' statements in file order, resolved as tinyobjloader resolves them:
// an 'mtllib' line loads the first of its files that opens (with tinyobjloader's MTL reader, from
// `searchPath`), skipping those loaded before; a 'usemtl' finds the names loaded so far (the
// first definition of a name wins) and sets the material of the faces after it. Returns false
// when the MTL reader reports an error, which only tinyobjloader's path words as the reader did.
bool resolveMaterials(const std::vector<ObjMaterialStatement>& statements, size_t faceCount,
                      const std::string& searchPath, ObjContent& content) {
  std::string directories = searchPath;
  if (!directories.empty() && directories.back() != '/') directories += '/';
  tinyobj::MaterialFileReader readMaterialFile(directories);
  std::set<std::string> loadedFiles;
  std::map<std::string, int> materialOf;
  std::string errors;
  content.faceMaterials.assign(faceCount, -1);
  int material = -1;
  size_t face = 0;
  for (const ObjMaterialStatement& statement : statements) {
    std::fill(content.faceMaterials.begin() + std::ptrdiff_t(face),
              content.faceMaterials.begin() + std::ptrdiff_t(statement.facesBefore), material);
    face = statement.facesBefore;
    if (!statement.isLibrary) {
      const auto found = materialOf.find(statement.argument);
      if (found == materialOf.end())
        content.materialWarnings += "material [ '" + statement.argument + "' ] not found in .mtl\n";
      material = found == materialOf.end() ? -1 : found->second;
      continue;
    }
    bool loaded = false;
    for (const std::string& name : libraryNames(statement.argument)) {
      if (loadedFiles.count(name)) {
        loaded = true;
        continue;
      }
      std::string warning, error;
      const bool opened = readMaterialFile(name, &content.materials, &materialOf, &warning, &error);
      content.materialWarnings += warning;
      errors += error;
      if (opened) {
        loaded = true;
        loadedFiles.insert(name);
        break;
      }
    }
    if (!loaded) content.materialWarnings += "Failed to load material file(s). Use default material.\n";
  }
  std::fill(content.faceMaterials.begin() + std::ptrdiff_t(face), content.faceMaterials.end(), material);
  return errors.empty();
}

// The file's content through geri's parser, or nothing when the parser declines the file.
// `searchPath` as for readThroughTinyobjloader(); materials are resolved only with one.
std::optional<ObjContent> readThroughGeriParser(const std::string& path, const std::string& searchPath,
                                                const ObjParseOptions& options) {
  const FileBytes file(path);
  ObjContent content;
  if (!parseObjStatements(file.view(), options, content.statements)) return std::nullopt;
  if (searchPath.empty()) return content;
  if (!resolveMaterials(content.statements.materialStatements, content.statements.faceSizes.size(), searchPath,
                        content))
    return std::nullopt;
  return content;
}

// ---- the checks both paths share ----------------------------------------------------------

// The first index of a value `isBad` says is bad, or values.size(); in parallel, as a reader's
// checks must not cost more than its parsing.
template <class T, class IsBad>
size_t firstBad(const std::vector<T>& values, IsBad isBad) {
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, values.size(), 1 << 16), values.size(),
      [&](const tbb::blocked_range<size_t>& range, size_t first) {
        for (size_t i = range.begin(); i < range.end() && i < first; ++i)
          if (isBad(values[i])) return i;
        return first;
      },
      [](size_t a, size_t b) { return std::min(a, b); });
}

void checkPositions(const std::string& path, const std::vector<Vec3f>& positions) {
  const size_t v = firstBad(positions, [](const Vec3f& p) { return !isFinite(p); });
  if (v < positions.size())
    fail(path, lineOfStatement(path, "v", v), "vertex " + std::to_string(v),
         "coordinate is infinite or too large for a float; expected finite numbers");
}

// The `v x y z r g b` extension (tinyobjloader keeps the colours only when every 'v' has them),
// as linear RGB. The values are display colours, taken as sRGB and decoded; files whose values
// exceed 1 were written on a 0–255 scale (as some scanners do) and are scaled down first.
std::vector<Vec3f> vertexColors(const std::vector<Vec3f>& colors, size_t positionCount) {
  if (colors.size() != positionCount || positionCount == 0) return {};
  double largest = 0;
  for (const Vec3f& c : colors) largest = std::max({largest, double(c.x), double(c.y), double(c.z)});
  const double scale = largest > 1.0 ? 1.0 / 255.0 : 1.0;
  const auto linear = [&](double c) { return linearFromSrgb(float(std::clamp(c * scale, 0.0, 1.0))); };
  std::vector<Vec3f> linearColors(positionCount);
  for (size_t v = 0; v < positionCount; ++v)
    linearColors[v] = Vec3f(linear(colors[v].x), linear(colors[v].y), linear(colors[v].z));
  return linearColors;
}

// Whether every corner's indices are in range, and which of them give or lack a uv or normal.
struct CornerSummary {
  bool allValid = true;
  bool normalGiven = false, normalMissing = false, uvGiven = false, uvMissing = false;
};

CornerSummary summarizeCorners(const ObjStatements& statements) {
  const size_t positionCount = statements.positions.size(), normalCount = statements.normals.size(),
               uvCount = statements.texcoords.size();
  const bool hasNormalIndices = !statements.normalIndices.empty(), hasUvIndices = !statements.texcoordIndices.empty();
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, statements.vertexIndices.size(), 1 << 16), CornerSummary(),
      [&](const tbb::blocked_range<size_t>& range, CornerSummary summary) {
        for (size_t c = range.begin(); c < range.end(); ++c) {
          summary.allValid &= statements.vertexIndices[c] < positionCount;
          if (hasNormalIndices) {
            const uint32_t n = statements.normalIndices[c];
            summary.allValid &= n == kObjNoIndex || n < normalCount;
            summary.normalMissing |= n == kObjNoIndex;
            summary.normalGiven |= n != kObjNoIndex;
          }
          if (hasUvIndices) {
            const uint32_t t = statements.texcoordIndices[c];
            summary.allValid &= t == kObjNoIndex || t < uvCount;
            summary.uvMissing |= t == kObjNoIndex;
            summary.uvGiven |= t != kObjNoIndex;
          }
        }
        return summary;
      },
      [](CornerSummary a, const CornerSummary& b) {
        a.allValid &= b.allValid;
        a.normalGiven |= b.normalGiven;
        a.normalMissing |= b.normalMissing;
        a.uvGiven |= b.uvGiven;
        a.uvMissing |= b.uvMissing;
        return a;
      });
}

// Throws for the first bad index in file order (a face's corners, each's vertex, normal, uv,
// then the face's material), in the words the reader always used: called once
// summarizeCorners() or the check of the materials found one.
[[noreturn]] void failAtFirstBadIndex(const std::string& path, const ObjContent& content, int materialCount) {
  const ObjStatements& statements = content.statements;
  const size_t positionCount = statements.positions.size();
  size_t corner = 0;
  for (size_t face = 0; face < statements.faceSizes.size(); ++face) {
    const auto where = [&] { return "face " + std::to_string(face); };
    for (uint32_t k = 0; k < statements.faceSizes[face]; ++k, ++corner) {
      const auto vertex = int32_t(statements.vertexIndices[corner]);
      if (vertex < 0 || size_t(vertex) >= positionCount)
        fail(path, lineOfStatement(path, "f", face), where(),
             vertex < 0
                 ? "a relative (negative) vertex index reaches before the first 'v'; expected -1 .. -(vertices so far)"
                 : "vertex index " + std::to_string(vertex + 1) + " is out of range; the file has " +
                       std::to_string(positionCount) + " vertices ('v' lines), indices are 1-based");
      // -1 is "no index"; anything else out of range is the file's fault.
      const auto checkAttribute = [&](const std::vector<uint32_t>& indices, size_t count, const char* what,
                                      const char* statement) {
        if (indices.empty()) return;
        const auto value = int32_t(indices[corner]);
        if (value != -1 && (value < 0 || size_t(value) >= count))
          fail(path, lineOfStatement(path, "f", face), where(),
               std::string(what) + " index " + (value < 0 ? "(relative) " : std::to_string(value + 1) + " ") +
                   "is out of range; the file has " + std::to_string(count) + " '" + statement + "' lines");
      };
      checkAttribute(statements.normalIndices, statements.normals.size(), "normal", "vn");
      checkAttribute(statements.texcoordIndices, statements.texcoords.size(), "texture coordinate", "vt");
    }
    const int material = content.faceMaterials[face];
    if (material < -1 || material >= materialCount)
      fail(path, lineOfStatement(path, "f", face), where(),
           "material id " + std::to_string(material) + " is out of range; expected -1 or below " +
               std::to_string(materialCount));
  }
  fail(path, 0, "", "an index is out of range");  // not reached: the caller found one
}

PolygonMesh meshFrom(const std::string& path, ObjContent content, const std::string& searchPath,
                     MeshReadWarnings& warnings) {
  // A missing MTL file or a 'usemtl' of an undefined name leaves faces without a material
  // (id -1), as a mesh without MTL has: the scene object's own material then applies.
  const std::string missingLibrary = missingMaterialFile(content.materialWarnings);
  if (!missingLibrary.empty()) {
    const int line = lineOfMtllib(path, missingLibrary);
    warnings.push_back(path + (line ? ":" + std::to_string(line) : std::string()) + ": material library '" +
                       missingLibrary + "' not found (looked in '" + searchPath +
                       "'); its materials are left out, the faces take the object's material");
  } else if (const std::vector<std::string> undefined = undefinedMaterialNames(content.materialWarnings);
             !undefined.empty()) {
    std::string names;
    for (const std::string& name : undefined) names += (names.empty() ? "'" : ", '") + name + "'";
    warnings.push_back(path + ": usemtl of " + (undefined.size() == 1 ? "material " : "materials ") + names +
                       ", which no MTL file defines; those faces take the object's material");
  }

  ObjStatements& statements = content.statements;
  checkPositions(path, statements.positions);
  if (content.faceError) throw *content.faceError;
  const int materialCount = int(content.materials.size());
  const CornerSummary corners = summarizeCorners(statements);
  if (!corners.allValid ||
      firstBad(content.faceMaterials, [&](int32_t m) { return m < -1 || m >= materialCount; }) <
          content.faceMaterials.size())
    failAtFirstBadIndex(path, content, materialCount);

  PolygonMesh mesh;
  mesh.colors.values = vertexColors(statements.colors, statements.positions.size());
  mesh.positions = std::move(statements.positions);
  mesh.normals.values = std::move(statements.normals);
  mesh.uvs.values = std::move(statements.texcoords);
  for (const auto& m : content.materials) {
    MeshMaterial material;
    material.name = m.name;
    material.ka = Vec3f(float(m.ambient[0]), float(m.ambient[1]), float(m.ambient[2]));
    material.kd = Vec3f(float(m.diffuse[0]), float(m.diffuse[1]), float(m.diffuse[2]));
    material.ks = Vec3f(float(m.specular[0]), float(m.specular[1]), float(m.specular[2]));
    material.shininess = float(m.shininess);
    material.emission = Vec3f(float(m.emission[0]), float(m.emission[1]), float(m.emission[2]));
    mesh.materials.push_back(std::move(material));
  }

  mesh.faceSizes = std::move(statements.faceSizes);
  mesh.faceIndices = std::move(statements.vertexIndices);
  if (materialCount > 0) mesh.faceMaterials = std::move(content.faceMaterials);
  // A file whose 'vn' (or 'vt') lines no face refers to has no normals (uvs) at all.
  std::vector<uint32_t> normalIndices, uvIndices;
  if (corners.normalGiven) normalIndices = std::move(statements.normalIndices);
  if (corners.uvGiven) uvIndices = std::move(statements.texcoordIndices);
  // Corners without a normal (or uv) while others have one get one, so that the attribute
  // stays one-per-corner as PolygonMesh requires: faces that came without normals get their
  // flat normal, appended as new values; uvs (0, 0).
  if (corners.normalGiven && corners.normalMissing) {
    size_t corner = 0;
    for (size_t f = 0; f < mesh.faceSizes.size(); ++f) {
      const uint32_t size = mesh.faceSizes[f];
      bool needsFlat = false;
      for (uint32_t k = 0; k < size; ++k) needsFlat |= normalIndices[corner + k] == kObjNoIndex;
      if (needsFlat) {
        const auto flatIndex = uint32_t(mesh.normals.values.size());
        mesh.normals.values.push_back(flatNormal(mesh.positions, mesh.faceIndices.data() + corner, size));
        for (uint32_t k = 0; k < size; ++k)
          if (normalIndices[corner + k] == kObjNoIndex) normalIndices[corner + k] = flatIndex;
      }
      corner += size;
    }
  }
  if (corners.uvGiven && corners.uvMissing) {
    const auto zeroIndex = uint32_t(mesh.uvs.values.size());
    mesh.uvs.values.emplace_back(0.0f, 0.0f);
    for (uint32_t& i : uvIndices)
      if (i == kObjNoIndex) i = zeroIndex;
  }

  // Attributes nothing refers to are dropped: an empty index list would make them per-vertex.
  if (normalIndices.empty()) mesh.normals.clear();
  else mesh.normals.indices = std::move(normalIndices);
  if (uvIndices.empty()) mesh.uvs.clear();
  else mesh.uvs.indices = std::move(uvIndices);
  return mesh;
}

ObjContent readContent(const std::string& path, const std::string& searchPath, const ObjReadOptions& options,
                       ObjParser* parsedBy) {
  if (options.geriParser) {
    if (std::optional<ObjContent> content = readThroughGeriParser(path, searchPath, options.parse)) {
      if (parsedBy) *parsedBy = ObjParser::Geri;
      return std::move(*content);
    }
  }
  if (parsedBy) *parsedBy = ObjParser::Tinyobjloader;
  return readThroughTinyobjloader(path, searchPath);
}

}  // namespace

PointCloud readObjPoints(const std::string& path) {
  // No search path: the materials are not needed, and tinyobjloader's path finds them where
  // it always looked.
  ObjContent content = readContent(path, "", ObjReadOptions(), nullptr);
  ObjStatements& statements = content.statements;
  checkPositions(path, statements.positions);
  PointCloud cloud;
  cloud.positions = std::move(statements.positions);
  const size_t normalCount = statements.normals.size();
  if (normalCount > 0 && normalCount != cloud.positions.size())
    fail(path, lineOfStatement(path, "vn", std::min(normalCount, cloud.positions.size())), "vn statement",
         std::to_string(normalCount) + " normals ('vn' lines) for " + std::to_string(cloud.positions.size()) +
             " points ('v' lines); expected one normal per point, in the same order, or none");
  cloud.normals = std::move(statements.normals);
  return cloud;
}

PolygonMesh readObj(const std::string& path, MeshReadWarnings& warnings, const ObjReadOptions& options,
                    ObjParser* parsedBy) {
  const std::filesystem::path directory = std::filesystem::path(path).parent_path();
  const std::string searchPath = directory.empty() ? "." : directory.string();
  return meshFrom(path, readContent(path, searchPath, options, parsedBy), searchPath, warnings);
}

PolygonMesh readObj(const std::string& path, MeshReadWarnings& warnings) {
  return readObj(path, warnings, ObjReadOptions(), nullptr);
}

}  // namespace geri::meshio
