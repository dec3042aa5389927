// geri's parallel OBJ parser (geometry/src/io/obj_parse.cpp) against tinyobjloader, which read
// every OBJ before it and reads what the parser declines: a large generated file read with one
// and two threads and in small chunks, equal bit for bit to tinyobjloader's own output; a
// small file with every kind of statement cut into chunks at every byte; the inputs the parser
// must decline, and the unusual ones it must read itself; and its numbers against strtof.
#include "io/obj_parse.h"
#include "io/readers.h"

#include <doctest/doctest.h>
#include <tbb/task_arena.h>
#include <tiny_obj_loader.h>

#include "scratch_dir.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace {

using geri::PolygonMesh;
using geri::Vec2f;
using geri::Vec3f;
using geri::meshio::ObjParser;
using geri::meshio::ObjReadOptions;
using geri::test::ScratchDir;

template <class T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Bit-for-bit equality of everything an OBJ gives a mesh.
void checkSameMesh(const PolygonMesh& a, const PolygonMesh& b) {
  CHECK(sameBits(a.positions, b.positions));
  CHECK(a.faceSizes == b.faceSizes);
  CHECK(a.faceIndices == b.faceIndices);
  CHECK(sameBits(a.normals.values, b.normals.values));
  CHECK(a.normals.indices == b.normals.indices);
  CHECK(sameBits(a.uvs.values, b.uvs.values));
  CHECK(a.uvs.indices == b.uvs.indices);
  CHECK(sameBits(a.colors.values, b.colors.values));
  CHECK(a.colors.indices == b.colors.indices);
  CHECK(a.faceMaterials == b.faceMaterials);
  REQUIRE(a.materials.size() == b.materials.size());
  for (size_t m = 0; m < a.materials.size(); ++m) {
    CHECK(a.materials[m].name == b.materials[m].name);
    CHECK(std::memcmp(&a.materials[m].kd, &b.materials[m].kd, sizeof(Vec3f)) == 0);
    CHECK(std::memcmp(&a.materials[m].ks, &b.materials[m].ks, sizeof(Vec3f)) == 0);
  }
}

// What readObj makes of a file: the mesh and warnings, or the error's message.
struct Outcome {
  PolygonMesh mesh;
  geri::MeshReadWarnings warnings;
  std::string error;
  ObjParser parsedBy = ObjParser::Geri;
};

Outcome readWith(const std::string& path, const ObjReadOptions& options) {
  Outcome outcome;
  try {
    outcome.mesh = geri::meshio::readObj(path, outcome.warnings, options, &outcome.parsedBy);
  } catch (const geri::InputError& e) {
    outcome.error = e.what();
  }
  return outcome;
}

ObjReadOptions chunksOf(size_t bytes) {
  ObjReadOptions options;
  options.parse.chunkBytes = bytes;
  return options;
}

ObjReadOptions tinyobjloaderAlone() {
  ObjReadOptions options;
  options.geriParser = false;
  return options;
}

void checkSameOutcome(const Outcome& a, const Outcome& b) {
  CHECK(a.error == b.error);
  CHECK(a.warnings == b.warnings);
  if (a.error.empty() && b.error.empty()) checkSameMesh(a.mesh, b.mesh);
}

const char* const kMtl = "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\nKs 0.5 0.5 0.5\n";

// A number as writers print them, in one of several styles, with a sign or not.
std::string number(std::mt19937& random) {
  std::uniform_real_distribution<double> value(-100.0, 100.0);
  const double v = value(random);
  char text[64];
  switch (random() % 8) {
    case 0: std::snprintf(text, sizeof text, "%.9g", v); break;
    case 1: std::snprintf(text, sizeof text, "%.6f", v); break;
    case 2: std::snprintf(text, sizeof text, "%.7e", v); break;
    case 3: std::snprintf(text, sizeof text, "%d", int(v)); break;
    case 4: std::snprintf(text, sizeof text, "%+.4f", v); break;
    case 5: std::snprintf(text, sizeof text, "%.3E", v / 1000); break;
    case 6: std::snprintf(text, sizeof text, "%.0f.", v); break;
    default: std::snprintf(text, sizeof text, "%.17g", v); break;
  }
  std::string s = text;
  // ".5" and "-.5" as some writers put them.
  if (s.size() > 2 && s[0] == '0' && s[1] == '.') s.erase(0, 1);
  if (s.size() > 3 && s[0] == '-' && s[1] == '0' && s[2] == '.') s.erase(1, 1);
  return s;
}

// An index into the `count` statements so far: absolute (1-based) or relative (negative).
std::string index(std::mt19937& random, size_t count) {
  const size_t back = random() % std::min<size_t>(count, 50);  // mostly nearby, as meshes are
  return random() % 2 ? std::to_string(count - back) : "-" + std::to_string(back + 1);
}

// A large OBJ in blocks of vertices, uvs, normals and faces: the four corner forms (per face,
// and now and then mixed within one), polygons of 3 to 7 corners, relative and absolute
// indices, 'usemtl' switches (one of a name the MTL lacks), groups, objects, smoothing groups,
// comments, blank lines, leading blanks and tabs, comments after coordinates, uvs with a w,
// and CRLF line ends on most lines (LF on the rest).
std::string largeObj(size_t faces, std::mt19937& random) {
  std::string obj;
  obj.reserve(faces * 64);
  const auto endLine = [&] { obj += random() % 8 ? "\r\n" : "\n"; };
  obj += "# generated for test_obj_parse\r\nmtllib large.mtl\r\n";
  size_t positions = 0, texcoords = 0, normals = 0;
  const char* const materials[] = {"red", "blue", "ghost"};
  for (size_t face = 0; face < faces;) {
    for (int i = 0; i < 24; ++i, ++positions) {
      obj += random() % 16 ? "v " : " \tv\t";
      obj += number(random) + " " + number(random) + " " + number(random);
      if (random() % 32 == 0) obj += " # a note";
      endLine();
    }
    for (int i = 0; i < 16; ++i, ++texcoords) {
      obj += "vt " + number(random) + " " + number(random) + (random() % 4 ? "" : " 0");
      endLine();
    }
    for (int i = 0; i < 16; ++i, ++normals) {
      obj += "vn " + number(random) + " " + number(random) + " " + number(random);
      endLine();
    }
    switch (random() % 16) {
      case 0: obj += std::string("usemtl ") + materials[random() % 3]; break;
      case 1: obj += "g part" + std::to_string(face); break;
      case 2: obj += "o object" + std::to_string(face); break;
      case 3: obj += random() % 2 ? "s 1" : "s off"; break;
      case 4: obj += "# a comment between blocks"; break;
      case 5: obj += "   "; break;
      default: break;
    }
    endLine();
    for (int f = 0; f < 40 && face < faces; ++f, ++face) {
      const size_t corners = 3 + random() % 5;
      const unsigned form = random() % 4;  // v, v/vt, v//vn, v/vt/vn
      obj += "f";
      for (size_t k = 0; k < corners; ++k) {
        const unsigned cornerForm = random() % 64 ? form : random() % 4;
        obj += random() % 16 ? " " : " \t ";
        obj += index(random, positions);
        if (cornerForm == 1) obj += "/" + index(random, texcoords);
        if (cornerForm == 2) obj += "//" + index(random, normals);
        if (cornerForm == 3) obj += "/" + index(random, texcoords) + "/" + index(random, normals);
      }
      if (random() % 16 == 0) obj += " ";
      endLine();
    }
  }
  return obj;
}

// tinyobjloader's own output for the file, concatenated over its shapes.
struct TinyobjloaderOutput {
  tinyobj::ObjReader reader;
  std::vector<uint32_t> faceSizes;
  std::vector<tinyobj::index_t> corners;
  std::vector<int> materialIds;
};

void readWithTinyobjloader(const std::string& path, TinyobjloaderOutput& out) {
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  REQUIRE(out.reader.ParseFromFile(path, config));
  for (const tinyobj::shape_t& shape : out.reader.GetShapes()) {
    out.faceSizes.insert(out.faceSizes.end(), shape.mesh.num_face_vertices.begin(), shape.mesh.num_face_vertices.end());
    out.corners.insert(out.corners.end(), shape.mesh.indices.begin(), shape.mesh.indices.end());
    out.materialIds.insert(out.materialIds.end(), shape.mesh.material_ids.begin(), shape.mesh.material_ids.end());
  }
}

// The mesh against tinyobjloader's output for the same file: the same statements to the bit,
// the same corners; where a corner has no normal (uv), one of those the reader appends.
void checkAgainstTinyobjloader(const PolygonMesh& mesh, const TinyobjloaderOutput& reference) {
  const tinyobj::attrib_t& attrib = reference.reader.GetAttrib();
  REQUIRE(mesh.positions.size() * 3 == attrib.vertices.size());
  CHECK(std::memcmp(mesh.positions.data(), attrib.vertices.data(), attrib.vertices.size() * sizeof(float)) == 0);
  REQUIRE(mesh.normals.values.size() * 3 >= attrib.normals.size());
  CHECK(std::memcmp(mesh.normals.values.data(), attrib.normals.data(), attrib.normals.size() * sizeof(float)) == 0);
  REQUIRE(mesh.uvs.values.size() * 2 >= attrib.texcoords.size());
  CHECK(std::memcmp(mesh.uvs.values.data(), attrib.texcoords.data(), attrib.texcoords.size() * sizeof(float)) == 0);
  CHECK(mesh.faceSizes == reference.faceSizes);
  REQUIRE(mesh.faceIndices.size() == reference.corners.size());
  REQUIRE(mesh.normals.indices.size() == reference.corners.size());
  REQUIRE(mesh.uvs.indices.size() == reference.corners.size());
  size_t wrong = 0;
  const size_t normalCount = attrib.normals.size() / 3, uvCount = attrib.texcoords.size() / 2;
  for (size_t c = 0; c < reference.corners.size(); ++c) {
    const tinyobj::index_t& corner = reference.corners[c];
    wrong += mesh.faceIndices[c] != uint32_t(corner.vertex_index);
    wrong += corner.normal_index >= 0 ? mesh.normals.indices[c] != uint32_t(corner.normal_index)
                                      : mesh.normals.indices[c] < normalCount;
    wrong += corner.texcoord_index >= 0 ? mesh.uvs.indices[c] != uint32_t(corner.texcoord_index)
                                        : mesh.uvs.indices[c] < uvCount;
  }
  CHECK(wrong == 0);
  CHECK(mesh.faceMaterials == std::vector<int32_t>(reference.materialIds.begin(), reference.materialIds.end()));
  REQUIRE(mesh.materials.size() == reference.reader.GetMaterials().size());
  for (size_t m = 0; m < mesh.materials.size(); ++m) CHECK(mesh.materials[m].name == reference.reader.GetMaterials()[m].name);
}

// Every kind of statement geri's parser reads, some of each form, on a few lines each, so that a
// cut at every byte falls inside each of them: the last line has no line end.
const char* const kEveryStatement =
    "# every statement\r\n"
    "mtllib every.mtl\r\n"
    "o first\n"
    "v 0 0 0\r\n"
    "  v\t1.5 -0 +2 # after the coordinates\r\n"
    "v .5 5. 1e-3\n"
    "v 1E+2 -2.5e-1 0.000001\r\n"
    "vt 0.25 0.75\r\n"
    "vt .5 1 0\n"
    "vn 0 0 1\r\n"
    "vn 0 1 0 # up\r\n"
    "vp 0.5 0.5\r\n"
    "\r\n"
    "   \t\r\n"
    "g sides\r\n"
    "s 1\r\n"
    "usemtl red\r\n"
    "f 1 2 3\r\n"
    "f 1/1 2/2 3/-1 4/-2\r\n"
    "usemtlblue\r\n"
    "f -4//-1 -3//-2 -2//1\n"
    "f 1/1/1 2/2/2 -1/-1/-1 \r\n"
    "l 1 2 3\r\n"
    "p 1 -1\r\n"
    "s off\r\n"
    "usemtl ghost\r\n"
    "v 3 3 3\r\n"
    "f\t-1 1  2\t3\r\n"
    "curv 0 1 1 2\r\n"
    "usemtl red\r\n"
    "f 5/2/2 -2/1 3//1";

const char* const kColoredVertices =
    "v 0 0 0 1 0 0\r\nv 1 0 0 0 1 0 # green\r\nv 0 1 0 0.5 0.5 255\r\nv 1 1 0 .2 .4 .6 1\r\nf 1 2 3\r\nf 2 4 3";

}  // namespace

TEST_SUITE("obj_parse") {

TEST_CASE("a large generated OBJ: one and two threads and small chunks give tinyobjloader's mesh, bit for bit") {
  ScratchDir dir;
  dir.write("large.mtl", kMtl);
  std::mt19937 random(2024);
  const std::string path = dir.write("large.obj", largeObj(250000, random));

  Outcome oneThread, twoThreads, smallChunks;
  tbb::task_arena(1).execute([&] { oneThread = readWith(path, ObjReadOptions()); });
  tbb::task_arena(2).execute([&] {
    twoThreads = readWith(path, ObjReadOptions());
    smallChunks = readWith(path, chunksOf(4096));
  });
  const Outcome tinyobjloaderPath = readWith(path, tinyobjloaderAlone());
  REQUIRE(oneThread.error == "");
  CHECK(oneThread.parsedBy == ObjParser::Geri);
  CHECK(twoThreads.parsedBy == ObjParser::Geri);
  CHECK(smallChunks.parsedBy == ObjParser::Geri);
  CHECK(tinyobjloaderPath.parsedBy == ObjParser::Tinyobjloader);
  CHECK(oneThread.mesh.faceCount() == 250000);
  CHECK(oneThread.mesh.materials.size() == 2);
  REQUIRE(oneThread.warnings.size() == 1);  // the 'ghost' material
  CHECK(oneThread.warnings[0].find("'ghost'") != std::string::npos);
  checkSameOutcome(oneThread, twoThreads);
  checkSameOutcome(oneThread, smallChunks);
  checkSameOutcome(oneThread, tinyobjloaderPath);

  TinyobjloaderOutput reference;
  readWithTinyobjloader(path, reference);
  checkAgainstTinyobjloader(oneThread.mesh, reference);
}

TEST_CASE("chunks cut at every byte, inside every kind of statement, give the same mesh") {
  ScratchDir dir;
  dir.write("every.mtl", kMtl);
  for (const char* text : {kEveryStatement, kColoredVertices}) {
    const std::string path = dir.write("every.obj", text);
    const Outcome whole = readWith(path, ObjReadOptions());
    REQUIRE(whole.error == "");
    CHECK(whole.parsedBy == ObjParser::Geri);
    checkSameOutcome(whole, readWith(path, tinyobjloaderAlone()));
    for (size_t bytes = 1; bytes <= std::strlen(text) + 1; ++bytes) {
      INFO("chunks of " << bytes << " bytes");
      const Outcome cut = readWith(path, chunksOf(bytes));
      CHECK(cut.parsedBy == ObjParser::Geri);
      checkSameOutcome(whole, cut);
    }
  }
  // What the fixtures are meant to hold.
  const Outcome every = readWith(dir.write("every.obj", kEveryStatement), ObjReadOptions());
  CHECK(every.mesh.faceSizes == std::vector<uint32_t>{3, 4, 3, 3, 4, 3});
  CHECK(every.mesh.faceMaterials == std::vector<int32_t>{0, 0, 1, 1, -1, 0});
  CHECK(every.mesh.colors.empty());
  const Outcome colored = readWith(dir.write("colored.obj", kColoredVertices), ObjReadOptions());
  CHECK(colored.mesh.colors.values.size() == 4);  // on a 0-255 scale, as one value exceeds 1
}

TEST_CASE("what geri's parser declines goes to tinyobjloader, as before") {
  ScratchDir dir;
  const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::pair<const char*, std::string> declined[] = {
      {"lone carriage return", triangle + "f 1 2 3\rf 1 3 2\n"},
      {"NUL byte", triangle + "f 1 2 3\n# " + std::string(1, '\0') + "\n"},
      {"comment before the coordinates", "v 0 0 # 1\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"},
      {"word in a coordinate", triangle + "v 1 x 2\nf 1 2 3\n"},
      {"two points in a number", triangle + "v 1.2.3 0 0\nf 1 2 3\n"},
      {"exponent without digits", triangle + "v 1e 0 0\nf 1 2 3\n"},
      {"lone point", triangle + "vt . 0\nf 1 2 3\n"},
      {"overflow", triangle + "v 1e39 0 0\nf 1 2 3\n"},
      {"underflow to zero", triangle + "v 1e-50 0 0\nf 1 2 3\n"},
      {"zero with a large exponent", triangle + "vn 0e500 0 1\nf 1 2 3\n"},
      {"zero index", triangle + "f 0 1 2\n"},
      {"index beyond int", triangle + "f 1 2 2147483648\n"},
      {"blank after a slash", triangle + "f 1/ 2/ 3/\n"},
      {"comment after a face", triangle + "f 1 2 3 # note\n"},
      {"two corners", triangle + "f 1 2\n"},
      {"uv index without uvs", triangle + "f 1/1 2/1 3/1\n"},
      {"skin weight", triangle + "vw 0 0 1\nf 1 2 3\n"},
      {"bad line index", triangle + "l 1 x\nf 1 2 3\n"},
      // tinyobjloader skips one blank after 'l' and 'p' and fails on a line of blanks after it
      // (found by fuzzing the two parsers against each other).
      {"points line of blanks", triangle + "f 1 2 3\np  \n"},
      {"second blank after 'l'", triangle + "f 1 2 3\nl  1 2\n"},
  };
  for (const auto& [what, text] : declined) {
    INFO(what);
    const std::string path = dir.write("declined.obj", text);
    const Outcome outcome = readWith(path, ObjReadOptions());
    CHECK(outcome.parsedBy == ObjParser::Tinyobjloader);
    checkSameOutcome(outcome, readWith(path, tinyobjloaderAlone()));
  }
}

TEST_CASE("unusual statements geri's parser reads itself, as tinyobjloader reads them") {
  ScratchDir dir;
  dir.write("unusual.mtl", kMtl);
  const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::pair<const char*, std::string> unusual[] = {
      {"UTF-8 byte order mark (tinyobjloader skips the first line)", "\xEF\xBB\xBFv 5 5 5\n" + triangle + "f 2 3 4\n"},
      {"missing coordinates are 0", "v 1\nv\t\nv 0 1\nf 1 2 3\n"},
      {"a w after x y z, no colour", "v 0 0 0 1\nv 1 0 0 1\nv 0 1 0 1\nf 1 2 3\n"},
      {"colours on some vertices only", "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0 0 0 1\nf 1 2 3\n"},
      {"relative uv resolving to none", triangle + "vn 0 0 1\nf 1/-1/1 2/-1/1 3/-1/1\n"},
      {"usemtl before its mtllib", triangle + "usemtl red\nmtllib unusual.mtl\nf 1 2 3\nusemtl red\nf 1 3 2\n"},
      {"mtllib of a missing file, then a found one", triangle + "mtllib none.mtl unusual.mtl\nusemtl blue\nf 1 2 3\n"},
      {"mtllib with a trailing blank and a missing file", triangle + "mtllib none.mtl \nf 1 2 3\n"},
      {"usemtl without a name", "mtllib unusual.mtl\n" + triangle + "usemtl\nf 1 2 3\n"},
      {"unknown statements and tags", triangle + "cstype bezier\ndeg 3\nt crease 2/1/0 1 2 0.5\nf 1 2 3\n"},
      {"a face at the end without a line end, after CRLF", triangle + "f 1 2 3\r\nf 1 3 2"},
      {"a last line ending in a carriage return", triangle + "f 1 2 3\r"},
      {"leading zeros and plus signs", triangle + "f +1 002 +03\n"},
      {"vn before any face, unused", triangle + "vn 0 0 1\nf 1 2 3\n"},
  };
  for (const auto& [what, text] : unusual) {
    INFO(what);
    const std::string path = dir.write("unusual.obj", text);
    const Outcome outcome = readWith(path, ObjReadOptions());
    CHECK(outcome.parsedBy == ObjParser::Geri);
    checkSameOutcome(outcome, readWith(path, tinyobjloaderAlone()));
  }
}

TEST_CASE("numbers round to the float strtof gives, midpoints and subnormals included") {
  std::vector<std::string> numbers = {
      "16777217",        // 2^24 + 1: halfway between two floats, to even
      "16777219",        // 2^24 + 3: halfway, up to even
      "0.500000014901161193847656250",  // 0.5 + 2^-25: halfway
      "0.50000001490116119384765625001",  // just above it
      "0.50000001490116119384765624999",  // just below it
      "3.4028235e38", "1.17549435e-38", "1.1754942e-38", "1e-40", "1.4e-45", "8e-46", "123456789012345678901234",
      "0.1", "0.2", "0.3", "9007199254740993", "1.00000006"};
  std::mt19937 random(7);
  for (int i = 0; i < 20000; ++i) {
    // Random digits and exponents, so that every rounding case of the fast path comes up.
    std::string digits = std::to_string(random() % 1000000000) + std::to_string(random() % 1000);
    digits.resize(1 + random() % digits.size());
    const int point = int(random() % (digits.size() + 1));
    std::string text = digits.substr(0, size_t(point)) + "." + digits.substr(size_t(point));
    if (text == ".") text = "0.0";
    if (random() % 2) text += "e" + std::to_string(int(random() % 60) - 35);
    if (random() % 2) text = "-" + text;
    numbers.push_back(text);
  }
  std::string obj;
  std::vector<std::string> kept;
  for (const std::string& n : numbers) {
    const float value = std::strtof(n.c_str(), nullptr);
    if (value == 0.0f || std::isinf(value)) continue;  // declined: tinyobjloader reads those
    kept.push_back(n);
    obj += "v " + n + " 0 0\n";
  }
  geri::meshio::ObjStatements statements;
  REQUIRE(geri::meshio::parseObjStatements(obj, geri::meshio::ObjParseOptions(), statements));
  REQUIRE(statements.positions.size() == kept.size());
  size_t wrong = 0;
  for (size_t i = 0; i < kept.size(); ++i) {
    const float expected = std::strtof(kept[i].c_str(), nullptr);
    if (std::memcmp(&statements.positions[i].x, &expected, sizeof(float)) != 0) {
      if (++wrong < 10) MESSAGE(kept[i] << ": " << statements.positions[i].x << " != " << expected);
    }
  }
  CHECK(wrong == 0);
}

}  // TEST_SUITE
