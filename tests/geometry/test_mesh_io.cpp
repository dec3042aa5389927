// readMesh() on small fixtures written here (a cube in every format, plus broken variants),
// and on two real models. Every broken input must end in an InputError that names the file and
// the line or element at fault, never in a crash or a different exception.
#include "geri/core/error.h"
#include "geri/geometry/mesh_io.h"

#include <doctest/doctest.h>

#include "base64.h"

#include "read_mesh_error.h"
#include "scratch_dir.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using geri::InputError;
using geri::PolygonMesh;
using geri::Vec2f;
using geri::Vec3f;

using geri::test::ScratchDir;

std::string errorOf(const std::string& path) { return geri::test::readMeshError(path); }

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

// Checks that reading `path` fails with an InputError naming the file and every one of `parts`.
void checkRejected(const std::string& path, std::initializer_list<std::string> parts) {
  const std::string message = errorOf(path);
  INFO("message: " << message);
  CHECK(contains(message, fs::path(path).filename().string()));
  CHECK_FALSE(contains(message, "<no error>"));
  CHECK_FALSE(contains(message, "<not an InputError"));
  for (const auto& part : parts) CHECK(contains(message, part));
}

// Reading must either succeed or fail with an InputError: anything else (another exception,
// a crash, a sanitizer report) is a bug. Used on truncated and corrupted files.
void checkSurvives(const std::string& path) {
  const std::string message = errorOf(path);
  INFO("message: " << message);
  CHECK_FALSE(contains(message, "<not an InputError"));
}

bool near(const Vec3f& a, const Vec3f& b, float eps = 1e-5f) {
  return std::fabs(a.x - b.x) < eps && std::fabs(a.y - b.y) < eps && std::fabs(a.z - b.z) < eps;
}

// ---- The cube every format describes -------------------------------------------------------

const std::array<Vec3f, 8> kCubePositions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(1, 1, 0), Vec3f(0, 1, 0),
                                             Vec3f(0, 0, 1), Vec3f(1, 0, 1), Vec3f(1, 1, 1), Vec3f(0, 1, 1)};
// Outward-facing (counter-clockwise seen from outside) quads: bottom, top, front, back, left, right.
const std::array<std::array<uint32_t, 4>, 6> kCubeQuads = {{{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                                            {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5}}};
const std::array<Vec3f, 6> kCubeFaceNormals = {Vec3f(0, 0, -1), Vec3f(0, 0, 1),  Vec3f(0, -1, 0),
                                               Vec3f(0, 1, 0),  Vec3f(-1, 0, 0), Vec3f(1, 0, 0)};

Vec3f cubeVertexNormal(size_t v) {
  const Vec3f d = kCubePositions[v] - Vec3f(0.5f);
  return d / geri::length(d);
}
Vec2f cubeUv(size_t v) { return Vec2f(kCubePositions[v].x, kCubePositions[v].y); }

void checkCubeTopology(const PolygonMesh& mesh) {
  REQUIRE(mesh.positions.size() == 8);
  REQUIRE(mesh.faceCount() == 6);
  REQUIRE(mesh.cornerCount() == 24);
  for (size_t v = 0; v < 8; ++v) CHECK(mesh.positions[v] == kCubePositions[v]);
  for (size_t f = 0; f < 6; ++f) {
    CHECK(mesh.faceSizes[f] == 4);
    for (size_t k = 0; k < 4; ++k) CHECK(mesh.faceIndices[4 * f + k] == kCubeQuads[f][k]);
  }
}

std::string number(double v) {
  char text[64];
  if (v == std::floor(v) && std::fabs(v) < 1e15) std::snprintf(text, sizeof text, "%lld", (long long)v);
  else std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

// ---- PLY writing ----------------------------------------------------------------------------

enum class PlyEncoding { Ascii, LittleEndian, BigEndian };

const char* formatLine(PlyEncoding encoding) {
  switch (encoding) {
    case PlyEncoding::Ascii: return "format ascii 1.0\n";
    case PlyEncoding::LittleEndian: return "format binary_little_endian 1.0\n";
    case PlyEncoding::BigEndian: return "format binary_big_endian 1.0\n";
  }
  return "";
}

// Appends values to a PLY body in the chosen encoding; `type` is a PLY type name.
class PlyBody {
 public:
  explicit PlyBody(PlyEncoding encoding) : encoding_(encoding) {}

  PlyBody& put(const std::string& type, double v) {
    if (encoding_ == PlyEncoding::Ascii) {
      bytes_ += number(v) + " ";
      return *this;
    }
    if (type == "char" || type == "int8") raw(int8_t(v));
    else if (type == "uchar" || type == "uint8") raw(uint8_t(v));
    else if (type == "short" || type == "int16") raw(int16_t(v));
    else if (type == "ushort" || type == "uint16") raw(uint16_t(v));
    else if (type == "int" || type == "int32") raw(int32_t(v));
    else if (type == "uint" || type == "uint32") raw(uint32_t(v));
    else if (type == "float" || type == "float32") raw(float(v));
    else if (type == "double" || type == "float64") raw(v);
    else FAIL("unknown PLY type in test: " << type);
    return *this;
  }
  PlyBody& endRecord() {
    if (encoding_ == PlyEncoding::Ascii) bytes_ += "\n";
    return *this;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  template <class T>
  void raw(T value) {
    char b[sizeof(T)];
    std::memcpy(b, &value, sizeof b);
    if (encoding_ == PlyEncoding::BigEndian) std::reverse(b, b + sizeof b);  // the test host is little-endian
    bytes_.append(b, sizeof b);
  }
  PlyEncoding encoding_;
  std::string bytes_;
};

// The cube with per-vertex normals and uvs in the plainest layout (the readers' fast path).
std::string simplePlyCube(PlyEncoding encoding) {
  std::string header = std::string("ply\n") + formatLine(encoding) +
                       "comment a unit cube\n"
                       "element vertex 8\n"
                       "property float x\nproperty float y\nproperty float z\n"
                       "property float nx\nproperty float ny\nproperty float nz\n"
                       "property float u\nproperty float v\n"
                       "element face 6\n"
                       "property list uchar int vertex_indices\n"
                       "end_header\n";
  PlyBody body(encoding);
  for (size_t v = 0; v < 8; ++v) {
    const Vec3f p = kCubePositions[v], n = cubeVertexNormal(v);
    const Vec2f t = cubeUv(v);
    body.put("float", p.x).put("float", p.y).put("float", p.z);
    body.put("float", n.x).put("float", n.y).put("float", n.z);
    body.put("float", t.x).put("float", t.y).endRecord();
  }
  for (const auto& quad : kCubeQuads) {
    body.put("uchar", 4);
    for (uint32_t i : quad) body.put("int", i);
    body.endRecord();
  }
  return header + body.bytes();
}

// The same cube with properties and elements the reader must step over, of every type, lists
// among them, s/t uv names, other count and index types and the vertex_index name.
std::string clutteredPlyCube(PlyEncoding encoding) {
  std::string header = std::string("ply\n") + formatLine(encoding) +
                       "comment scanner output\n"
                       "obj_info made by hand\n"
                       "element camera 1\n"
                       "property double focal\nproperty list uint8 float32 distortion\n"
                       "element vertex 8\n"
                       "property uchar red\n"
                       "property double x\nproperty float32 y\nproperty float64 z\n"
                       "property list uchar short junk\n"
                       "property int16 quality\n"
                       "property float nx\nproperty float ny\nproperty float nz\n"
                       "property float s\nproperty float t\n"
                       "property uint32 id\n"
                       "element edge 2\n"
                       "property int vertex1\nproperty int vertex2\nproperty char crease\n"
                       "element face 6\n"
                       "property ushort flags\n"
                       "property list int ushort vertex_index\n"
                       "property list uchar float texcoord\n"
                       "property int8 tag\n"
                       "element empty 3\n"
                       "element trailer 1\n"
                       "property list uint uint16 stuff\n"
                       "end_header\n";
  PlyBody body(encoding);
  body.put("double", 35.0).put("uint8", 2).put("float32", 0.25).put("float32", -0.5).endRecord();
  for (size_t v = 0; v < 8; ++v) {
    const Vec3f p = kCubePositions[v], n = cubeVertexNormal(v);
    const Vec2f t = cubeUv(v);
    body.put("uchar", 200).put("double", p.x).put("float32", p.y).put("float64", p.z);
    body.put("uchar", v % 3);
    for (size_t k = 0; k < v % 3; ++k) body.put("short", -7);
    body.put("int16", 12);
    body.put("float", n.x).put("float", n.y).put("float", n.z);
    body.put("float", t.x).put("float", t.y).put("uint32", 4000000000.0).endRecord();
  }
  body.put("int", 0).put("int", 1).put("char", -3).endRecord();
  body.put("int", 1).put("int", 2).put("char", 3).endRecord();
  for (const auto& quad : kCubeQuads) {
    body.put("ushort", 65535).put("int", 4);
    for (uint32_t i : quad) body.put("ushort", i);
    body.put("uchar", 8);
    for (int k = 0; k < 8; ++k) body.put("float", 0.5);
    body.put("int8", -1).endRecord();
  }
  body.put("uint", 2).put("uint16", 1).put("uint16", 2).endRecord();
  return header + body.bytes();
}

void checkPlyCube(const PolygonMesh& mesh) {
  checkCubeTopology(mesh);
  REQUIRE(mesh.normals.values.size() == 8);
  CHECK_FALSE(mesh.normals.perCorner());
  REQUIRE(mesh.uvs.values.size() == 8);
  CHECK_FALSE(mesh.uvs.perCorner());
  for (size_t v = 0; v < 8; ++v) {
    CHECK(near(mesh.normals.values[v], cubeVertexNormal(v)));
    CHECK(mesh.uvs.values[v].x == cubeUv(v).x);
    CHECK(mesh.uvs.values[v].y == cubeUv(v).y);
  }
  CHECK(mesh.faceMaterials.empty());
  CHECK(mesh.materials.empty());
}

bool sameMesh(const PolygonMesh& a, const PolygonMesh& b) {
  const auto sameVec3 = [](const std::vector<Vec3f>& x, const std::vector<Vec3f>& y) { return x == y; };
  const auto sameVec2 = [](const std::vector<Vec2f>& x, const std::vector<Vec2f>& y) {
    if (x.size() != y.size()) return false;
    for (size_t i = 0; i < x.size(); ++i)
      if (x[i].x != y[i].x || x[i].y != y[i].y) return false;
    return true;
  };
  return sameVec3(a.positions, b.positions) && a.faceSizes == b.faceSizes && a.faceIndices == b.faceIndices &&
         sameVec3(a.normals.values, b.normals.values) && a.normals.indices == b.normals.indices &&
         sameVec2(a.uvs.values, b.uvs.values) && a.uvs.indices == b.uvs.indices;
}

// ---- OBJ and OFF fixtures ------------------------------------------------------------------

std::string objCubeWithMaterials() {
  std::string obj = "# cube with per-corner normals and uvs\nmtllib cube.mtl\n";
  for (const Vec3f& p : kCubePositions) obj += "v " + number(p.x) + " " + number(p.y) + " " + number(p.z) + "\n";
  obj += "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
  for (const Vec3f& n : kCubeFaceNormals) obj += "vn " + number(n.x) + " " + number(n.y) + " " + number(n.z) + "\n";
  for (size_t f = 0; f < 6; ++f) {
    if (f == 0) obj += "usemtl red\n";
    if (f == 2) obj += "usemtl blue\n";
    if (f == 5) obj += "usemtl undefined_material\n";
    obj += "f";
    for (size_t k = 0; k < 4; ++k)
      obj += " " + std::to_string(kCubeQuads[f][k] + 1) + "/" + std::to_string(k + 1) + "/" + std::to_string(f + 1);
    obj += "\n";
  }
  return obj;
}

const char* const kCubeMtl =
    "# two materials; blue comes first, so it gets id 0\n"
    "newmtl blue\nKa 0 0 0.1\nKd 0 0 1\nKs 0.2 0.2 0.2\nNs 10\nKe 2 2 2\n"
    "newmtl red\nKa 0.1 0 0\nKd 1 0 0\nKs 0.5 0.5 0.5\nNs 64\n";

std::string offCube(const std::string& keyword, bool countsOnHeaderLine) {
  std::string off = keyword + (countsOnHeaderLine ? " 8 6 12\n" : "\n# counts follow\n\n8 6 12\n");
  for (const Vec3f& p : kCubePositions)
    off += number(p.x) + " " + number(p.y) + " " + number(p.z) + (keyword == "COFF" ? " 255 0 0 255" : "") + "\n";
  for (const auto& quad : kCubeQuads)
    off += "4 " + std::to_string(quad[0]) + " " + std::to_string(quad[1]) + " " + std::to_string(quad[2]) + " " +
           std::to_string(quad[3]) + " 0.5 0.5 0.5  # colour\n";
  return off;
}

// ---- glTF fixtures ---------------------------------------------------------------------------

using geri::test::base64;

template <class T>
void append(std::string& bytes, T value) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof b);
  bytes.append(b, sizeof b);
}

// A unit quad in z = 0 (4 vertices: positions, normals, uvs; 6 ushort indices), as one buffer:
// positions at 0 (48 bytes), normals at 48 (48), uvs at 96 (32), indices at 128 (12).
std::string quadBuffer(uint16_t lastIndex = 3) {
  std::string bytes;
  const float positions[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  for (const auto& p : positions)
    for (float c : p) append(bytes, c);
  for (int v = 0; v < 4; ++v) {
    append(bytes, 0.0f);
    append(bytes, 0.0f);
    append(bytes, 1.0f);
  }
  for (const auto& p : positions) {
    append(bytes, p[0]);
    append(bytes, p[1]);
  }
  for (uint16_t i : {uint16_t(0), uint16_t(1), uint16_t(2), uint16_t(0), uint16_t(2), lastIndex}) append(bytes, i);
  return bytes;
}

struct GltfOptions {
  std::string nodes = R"([{"translation":[10,0,0],"scale":[2,2,2],"children":[1]},
                          {"mesh":0,"rotation":[0,0,0.70710678,0.70710678]}])";
  std::string scene = R"("scene":0,"scenes":[{"nodes":[0]}],)";
  int positionCount = 4;
  int mode = 4;
  std::string normalsStride = "";
  uint16_t lastIndex = 3;
};

// The glTF JSON for the quad; `bufferEntry` is the buffer object (with or without a uri).
std::string quadGltfJson(const GltfOptions& options, const std::string& bufferEntry) {
  return std::string(R"({"asset":{"version":"2.0"},)") + options.scene + R"("nodes":)" + options.nodes + "," +
         R"("meshes":[{"name":"quad","primitives":[{"attributes":{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2},)" +
         R"("indices":3,"material":0,"mode":)" + std::to_string(options.mode) + "}]}]," +
         R"("materials":[{"name":"gold","pbrMetallicRoughness":{"baseColorFactor":[1,0.8,0.2,1]},)" +
         R"("emissiveFactor":[0.5,0,0]}],)" + R"("buffers":[)" + bufferEntry + "]," +
         R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},)" +
         R"({"buffer":0,"byteOffset":48,"byteLength":48)" + options.normalsStride + "}," +
         R"({"buffer":0,"byteOffset":96,"byteLength":32},)" +
         R"({"buffer":0,"byteOffset":128,"byteLength":12}],)" +
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":)" + std::to_string(options.positionCount) +
         R"(,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)" +
         R"({"bufferView":1,"componentType":5126,"count":4,"type":"VEC3"},)" +
         R"({"bufferView":2,"componentType":5126,"count":4,"type":"VEC2"},)" +
         R"({"bufferView":3,"componentType":5123,"count":6,"type":"SCALAR"}]})";
}

std::string quadGltf(const GltfOptions& options = {}) {
  const std::string buffer = quadBuffer(options.lastIndex);
  return quadGltfJson(options, R"({"byteLength":)" + std::to_string(buffer.size()) +
                                   R"(,"uri":"data:application/octet-stream;base64,)" + base64(buffer) + "\"}");
}

std::string quadGlb(const GltfOptions& options = {}) {
  std::string buffer = quadBuffer(options.lastIndex);
  std::string json = quadGltfJson(options, R"({"byteLength":)" + std::to_string(buffer.size()) + "}");
  while (json.size() % 4) json += ' ';
  while (buffer.size() % 4) buffer += '\0';
  std::string glb = "glTF";
  append(glb, uint32_t(2));
  append(glb, uint32_t(12 + 8 + json.size() + 8 + buffer.size()));
  append(glb, uint32_t(json.size()));
  glb += "JSON" + json;
  append(glb, uint32_t(buffer.size()));
  glb += std::string("BIN\0", 4) + buffer;
  return glb;
}

// The quad under the default node tree: rotated 90 degrees about z, scaled by 2, moved by +10 in x.
void checkTransformedQuad(const PolygonMesh& mesh) {
  REQUIRE(mesh.positions.size() == 4);
  CHECK(near(mesh.positions[0], Vec3f(10, 0, 0)));
  CHECK(near(mesh.positions[1], Vec3f(10, 2, 0)));
  CHECK(near(mesh.positions[2], Vec3f(8, 2, 0)));
  CHECK(near(mesh.positions[3], Vec3f(8, 0, 0)));
  REQUIRE(mesh.faceCount() == 2);
  CHECK(mesh.faceSizes == std::vector<uint32_t>{3, 3});
  CHECK(mesh.faceIndices == std::vector<uint32_t>{0, 1, 2, 0, 2, 3});
  REQUIRE(mesh.normals.values.size() == 4);
  CHECK_FALSE(mesh.normals.perCorner());
  for (const Vec3f& n : mesh.normals.values) CHECK(near(n, Vec3f(0, 0, 1)));
  REQUIRE(mesh.uvs.values.size() == 4);
  CHECK(mesh.uvs.values[2].x == 1.0f);
  CHECK(mesh.uvs.values[2].y == 0.0f);  // glTF v = 1 (top) becomes geri v = 0
  REQUIRE(mesh.materials.size() == 1);
  CHECK(mesh.materials[0].name == "gold");
  CHECK(near(mesh.materials[0].kd, Vec3f(1, 0.8f, 0.2f)));
  CHECK(near(mesh.materials[0].emission, Vec3f(0.5f, 0, 0)));
  CHECK(mesh.faceMaterials == std::vector<int32_t>{0, 0});
}

// Every prefix of a valid file, and copies with bytes overwritten by noise.
void checkDamagedCopiesSurvive(const ScratchDir& dir, const std::string& name, const std::string& valid) {
  for (size_t length = 0; length < valid.size(); ++length) checkSurvives(dir.write(name, valid.substr(0, length)));
  std::mt19937 random(12345);
  for (int round = 0; round < 300; ++round) {
    std::string damaged = valid;
    const int changes = 1 + int(random() % 4);
    for (int c = 0; c < changes; ++c) damaged[random() % damaged.size()] = char(random() % 256);
    checkSurvives(dir.write(name, damaged));
  }
}

std::string dataDirectory() {
#ifdef GERI_TEST_DATA_DIR
  return GERI_TEST_DATA_DIR;
#else
  return "";
#endif
}

}  // namespace

TEST_SUITE("mesh_io") {

// ---- dispatch ------------------------------------------------------------------------------

TEST_CASE("a missing file is an InputError naming it") {
  ScratchDir dir;
  checkRejected(dir.path("nowhere.obj"), {"does not exist"});
  checkRejected(dir.path("nowhere.ply"), {"does not exist"});
}

TEST_CASE("an unknown extension is an InputError listing the supported ones") {
  ScratchDir dir;
  checkRejected(dir.write("model.3ds", "solid x\n"), {".3ds", ".obj", ".ply", ".off", ".stl", ".gltf", ".glb"});
  checkRejected(dir.write("model", "OFF\n0 0 0\n"), {"no extension"});
}

TEST_CASE("a directory is an InputError") {
  ScratchDir dir;
  fs::create_directories(dir.path("folder.off"));
  checkRejected(dir.path("folder.off"), {"directory"});
}

TEST_CASE("extensions are matched case-insensitively") {
  ScratchDir dir;
  checkCubeTopology(geri::readMesh(dir.write("CUBE.OFF", offCube("OFF", false))));
  checkPlyCube(geri::readMesh(dir.write("Cube.Ply", simplePlyCube(PlyEncoding::Ascii))));
}

// ---- PLY -----------------------------------------------------------------------------------

TEST_CASE("PLY cube: ASCII, little- and big-endian binary give the same mesh") {
  ScratchDir dir;
  const PolygonMesh ascii = geri::readMesh(dir.write("ascii.ply", simplePlyCube(PlyEncoding::Ascii)));
  const PolygonMesh little = geri::readMesh(dir.write("le.ply", simplePlyCube(PlyEncoding::LittleEndian)));
  const PolygonMesh big = geri::readMesh(dir.write("be.ply", simplePlyCube(PlyEncoding::BigEndian)));
  checkPlyCube(ascii);
  checkPlyCube(little);
  checkPlyCube(big);
  CHECK(sameMesh(ascii, little));
  CHECK(sameMesh(ascii, big));
}

TEST_CASE("PLY: other elements and properties, lists included, are skipped in every encoding") {
  ScratchDir dir;
  const PolygonMesh reference = geri::readMesh(dir.write("ref.ply", simplePlyCube(PlyEncoding::Ascii)));
  for (PlyEncoding encoding : {PlyEncoding::Ascii, PlyEncoding::LittleEndian, PlyEncoding::BigEndian}) {
    const PolygonMesh mesh = geri::readMesh(dir.write("cluttered.ply", clutteredPlyCube(encoding)));
    checkPlyCube(mesh);
    CHECK(sameMesh(mesh, reference));
  }
}

TEST_CASE("PLY: CRLF header lines and texture_u/texture_v names") {
  ScratchDir dir;
  const std::string ply =
      "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "property float texture_u\r\nproperty float texture_v\r\nelement face 1\r\n"
      "property list uchar uint vertex_indices\r\nend_header\r\n"
      "0 0 0 0 0\r\n1 0 0 1 0\r\n0 1 0 0 1\r\n3 0 1 2\r\n";
  const PolygonMesh mesh = geri::readMesh(dir.write("crlf.ply", ply));
  CHECK(mesh.positions.size() == 3);
  CHECK(mesh.faceIndices == std::vector<uint32_t>{0, 1, 2});
  REQUIRE(mesh.uvs.values.size() == 3);
  CHECK(mesh.uvs.values[2].y == 1.0f);
  CHECK(mesh.normals.empty());
}

TEST_CASE("PLY: a truncated binary file names the record where it ends") {
  ScratchDir dir;
  const std::string full = simplePlyCube(PlyEncoding::LittleEndian);
  // 6 faces of 17 bytes each end the file: dropping 20 bytes cuts into face 4.
  checkRejected(dir.write("truncated.ply", full.substr(0, full.size() - 20)), {"face 4", "truncated"});
  const std::string cluttered = clutteredPlyCube(PlyEncoding::BigEndian);
  checkRejected(dir.write("truncated_be.ply", cluttered.substr(0, cluttered.size() - 30)), {"truncated"});
}

TEST_CASE("PLY: header counts larger than the data are rejected before allocating") {
  ScratchDir dir;
  std::string ply = simplePlyCube(PlyEncoding::LittleEndian);
  const std::string bigCount = "element vertex 4000000000\n";
  ply.replace(ply.find("element vertex 8\n"), std::strlen("element vertex 8\n"), bigCount);
  checkRejected(dir.write("huge.ply", ply), {":4:", "header declares 4000000000 'vertex'"});

  std::string faces = simplePlyCube(PlyEncoding::BigEndian);
  faces.replace(faces.find("element face 6\n"), std::strlen("element face 6\n"), "element face 60\n");
  // Faces may be as short as one byte, so 60 pass the size check and the body runs out at face 6.
  checkRejected(dir.write("faces.ply", faces), {"face 6", "truncated"});

  // A list claiming 200 entries of 4 bytes where only a few bytes remain.
  std::string list = simplePlyCube(PlyEncoding::LittleEndian);
  list[list.size() - 17] = char(200);
  checkRejected(dir.write("list.ply", list), {"face 5", "200 entries"});
}

TEST_CASE("PLY: out-of-range and negative face indices name the face (and the line in ASCII)") {
  ScratchDir dir;
  std::string ascii = simplePlyCube(PlyEncoding::Ascii);
  ascii.replace(ascii.find("4 2 3 7 6"), 9, "4 2 3 8 6");  // face 3, on line 27
  checkRejected(dir.write("range.ply", ascii), {":27:", "face 3", "vertex index 8", "out of range"});

  std::string negative = simplePlyCube(PlyEncoding::Ascii);
  negative.replace(negative.find("4 0 4 7 3"), 9, "4 0 4 -1 3");  // face 4, line 28
  checkRejected(dir.write("negative.ply", negative), {":28:", "face 4", "-1"});

  for (PlyEncoding encoding : {PlyEncoding::LittleEndian, PlyEncoding::BigEndian}) {
    std::string binary = simplePlyCube(encoding);
    // Face 2 starts 4 records of 17 bytes before the end; its third index is 1 + 2 * 4 bytes in.
    const size_t at = binary.size() - 4 * 17 + 1 + 2 * 4;
    const uint32_t bad = 99;
    char b[4];
    std::memcpy(b, &bad, 4);
    if (encoding == PlyEncoding::BigEndian) std::reverse(b, b + 4);
    binary.replace(at, 4, b, 4);
    checkRejected(dir.write("range_bin.ply", binary), {"face 2", "vertex index 99", "byte offset"});
  }
  // The generic (cluttered) path as well.
  std::string cluttered = clutteredPlyCube(PlyEncoding::Ascii);
  cluttered.replace(cluttered.find("65535 4 1 2 6 5"), 15, "65535 4 1 2 6 50");
  checkRejected(dir.write("range_cluttered.ply", cluttered), {"face 5", "vertex index 50"});
}

TEST_CASE("PLY: NaN coordinates are rejected naming the vertex") {
  ScratchDir dir;
  std::string binary = simplePlyCube(PlyEncoding::LittleEndian);
  const size_t vertex2y = binary.find("end_header\n") + 11 + 2 * 32 + 4;
  const float nan = std::nanf("");
  binary.replace(vertex2y, 4, reinterpret_cast<const char*>(&nan), 4);
  checkRejected(dir.write("nan.ply", binary), {"vertex 2", "NaN", "'y'"});

  std::string ascii = simplePlyCube(PlyEncoding::Ascii);
  const size_t line = ascii.find("\n1 1 0 ");  // vertex 2 starts after this newline
  ascii.replace(line + 1, 1, "nan");
  checkRejected(dir.write("nan_ascii.ply", ascii), {":18:", "vertex 2", "NaN"});
}

TEST_CASE("PLY: malformed headers name the header line") {
  ScratchDir dir;
  const std::string good = simplePlyCube(PlyEncoding::Ascii);
  const auto variant = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  checkRejected(dir.write("type.ply", variant("property float nx", "property float128 nx")), {":8:", "property"});
  {  // a line that is no keyword is read as a comment, with a warning (more in test_mesh_files.cpp)
    geri::MeshReadWarnings warnings;
    CHECK(geri::readMesh(dir.write("keyword.ply", variant("comment a unit cube", "colour a unit cube")), &warnings)
              .faceCount() == 6);
    REQUIRE(warnings.size() == 1);
    CHECK(contains(warnings[0], "keyword.ply:3: header line 'colour a unit cube'"));
  }
  checkRejected(dir.write("format.ply", variant("format ascii 1.0", "format utf8 1.0")), {":2:", "utf8"});
  checkRejected(dir.write("magic.ply", variant("ply\n", "PLY\n")), {":1:", "ply"});
  checkRejected(dir.write("noend.ply", good.substr(0, good.find("end_header"))), {"end_header"});
  checkRejected(dir.write("noz.ply", variant("property float z\n", "")), {"z"});
  checkRejected(dir.write("noindices.ply", variant("vertex_indices", "corners")), {"vertex_indices"});
  checkRejected(dir.write("floatindices.ply", variant("list uchar int vertex_indices", "list uchar float vertex_indices")),
                {"floating-point"});
  checkRejected(dir.write("notanumber.ply", variant("\n1 0 0 ", "\n1 zero 0 ")), {":17:", "vertex 1", "zero"});
  checkRejected(dir.write("bigcount.ply", variant("\n4 2 3 7 6", "\n99999999999999999999 2 3 7 6")), {":27:", "face 3", "uchar"});
  checkRejected(dir.write("bigindex.ply", variant("\n4 2 3 7 6", "\n4 2 3 7 1e300")), {":27:", "face 3", "int"});
}

TEST_CASE("PLY: damaged files never crash the reader") {
  ScratchDir dir;
  checkDamagedCopiesSurvive(dir, "damaged.ply", simplePlyCube(PlyEncoding::LittleEndian));
  checkDamagedCopiesSurvive(dir, "damaged.ply", clutteredPlyCube(PlyEncoding::BigEndian));
  checkDamagedCopiesSurvive(dir, "damaged.ply", clutteredPlyCube(PlyEncoding::Ascii));
}

// ---- OFF -----------------------------------------------------------------------------------

TEST_CASE("OFF cube: header variants, comments, colour columns") {
  ScratchDir dir;
  checkCubeTopology(geri::readMesh(dir.write("cube.off", offCube("OFF", false))));
  checkCubeTopology(geri::readMesh(dir.write("oneline.off", offCube("OFF", true))));
  checkCubeTopology(geri::readMesh(dir.write("colour.off", offCube("COFF", false))));
  const PolygonMesh plain = geri::readMesh(dir.write("plain.off", offCube("OFF", false)));
  CHECK(plain.normals.empty());
  CHECK(plain.uvs.empty());
  CHECK(plain.faceMaterials.empty());
}

TEST_CASE("OFF: NOFF vertices carry normals") {
  ScratchDir dir;
  const PolygonMesh mesh =
      geri::readMesh(dir.write("n.off", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n"));
  REQUIRE(mesh.normals.values.size() == 3);
  CHECK(mesh.normals.values[1] == Vec3f(0, 0, 1));
  CHECK(mesh.faceIndices == std::vector<uint32_t>{0, 1, 2});
}

TEST_CASE("OFF: bad input names the line and element") {
  ScratchDir dir;
  const std::string good = offCube("OFF", true);  // header line 1, vertices 2-9, faces 10-15
  const auto variant = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  checkRejected(dir.write("range.off", variant("4 2 3 7 6", "4 2 3 7 8")), {":13:", "face 3", "vertex index 8"});
  checkRejected(dir.write("negative.off", variant("4 2 3 7 6", "4 2 -3 7 6")), {":13:", "face 3", "-3"});
  checkRejected(dir.write("nan.off", variant("\n1 1 0\n", "\n1 nan 0\n")), {":4:", "vertex 2", "NaN"});
  checkRejected(dir.write("inf.off", variant("\n1 1 0\n", "\n1 1e999 0\n")), {":4:", "vertex 2"});
  checkRejected(dir.write("short.off", variant("4 2 3 7 6 0.5 0.5 0.5  # colour", "4 2 3")), {":13:", "face 3"});
  checkRejected(dir.write("fewer.off", good.substr(0, good.find("4 1 2 6 5"))), {"face 5", "file ends"});
  checkRejected(dir.write("vertex.off", variant("\n0 1 1\n", "\n0 1\n")), {":9:", "vertex 7"});
  checkRejected(dir.write("huge.off", "OFF\n4000000000 4000000000 0\n0 0 0\n"), {":2:", "header declares"});
  checkRejected(dir.write("keyword.off", "4OFF\n1 0 0\n0 0 0 0\n"), {":1:", "4OFF"});
  checkRejected(dir.write("empty.off", ""), {"empty"});
  checkRejected(dir.write("zero.off", variant("4 2 3 7 6", "0")), {":13:", "face 3"});
}

TEST_CASE("OFF: damaged files never crash the reader") {
  ScratchDir dir;
  checkDamagedCopiesSurvive(dir, "damaged.off", offCube("OFF", false));
}

// ---- OBJ -----------------------------------------------------------------------------------

TEST_CASE("OBJ cube with MTL: welded positions, per-corner normals and uvs, materials and face ids") {
  ScratchDir dir;
  dir.write("cube.mtl", kCubeMtl);
  const PolygonMesh mesh = geri::readMesh(dir.write("cube.obj", objCubeWithMaterials()));
  checkCubeTopology(mesh);

  REQUIRE(mesh.normals.perCorner());
  REQUIRE(mesh.normals.indices.size() == 24);
  REQUIRE(mesh.normals.values.size() == 6);
  REQUIRE(mesh.uvs.perCorner());
  REQUIRE(mesh.uvs.indices.size() == 24);
  REQUIRE(mesh.uvs.values.size() == 4);
  for (size_t f = 0; f < 6; ++f)
    for (size_t k = 0; k < 4; ++k) {
      CHECK(mesh.normals.values[mesh.normals.indices[4 * f + k]] == kCubeFaceNormals[f]);
      CHECK(mesh.uvs.indices[4 * f + k] == k);
    }
  CHECK(mesh.uvs.values[2].x == 1.0f);
  CHECK(mesh.uvs.values[2].y == 1.0f);

  REQUIRE(mesh.materials.size() == 2);
  const geri::MeshMaterial& blue = mesh.materials[0];
  const geri::MeshMaterial& red = mesh.materials[1];
  CHECK(blue.name == "blue");
  CHECK(near(blue.kd, Vec3f(0, 0, 1)));
  CHECK(near(blue.ka, Vec3f(0, 0, 0.1f)));
  CHECK(near(blue.ks, Vec3f(0.2f)));
  CHECK(blue.shininess == doctest::Approx(10));
  CHECK(near(blue.emission, Vec3f(2)));
  CHECK(red.name == "red");
  CHECK(near(red.kd, Vec3f(1, 0, 0)));
  CHECK(near(red.ka, Vec3f(0.1f, 0, 0)));
  CHECK(near(red.ks, Vec3f(0.5f)));
  CHECK(red.shininess == doctest::Approx(64));
  CHECK(near(red.emission, Vec3f(0)));
  // Faces 0-1 use red, 2-4 blue, 5 a material the MTL does not define.
  CHECK(mesh.faceMaterials == std::vector<int32_t>{1, 1, 0, 0, 0, -1});
}

TEST_CASE("OBJ: polygons stay polygons") {
  ScratchDir dir;
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 2 0\nv -1 1 0\n"
      "f 1 2 3 4 5\n"
      "f 1 2 3 4 5 6\n"
      "f 1 2 3\n";
  const PolygonMesh mesh = geri::readMesh(dir.write("ngon.obj", obj));
  CHECK(mesh.positions.size() == 6);
  CHECK(mesh.faceSizes == std::vector<uint32_t>{5, 6, 3});
  CHECK(mesh.faceIndices == std::vector<uint32_t>{0, 1, 2, 3, 4, 0, 1, 2, 3, 4, 5, 0, 1, 2});
  CHECK(mesh.normals.empty());
  CHECK(mesh.uvs.empty());
  CHECK(mesh.faceMaterials.empty());
  CHECK(mesh.materials.empty());
}

TEST_CASE("OBJ: negative indices are relative to the statements read so far") {
  ScratchDir dir;
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvt 0.25 0.75\n"
      "f -3/-1/-1 -2/-1/-1 -1/-1/-1\n"
      "v 5 5 5\nv 6 5 5\nv 5 6 5\nvn 1 0 0\n"
      "f -3//-1 -2//-1 -1//-2\n"
      "f 1 -2 -1\n";
  const PolygonMesh mesh = geri::readMesh(dir.write("relative.obj", obj));
  REQUIRE(mesh.positions.size() == 6);
  CHECK(mesh.faceIndices == std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 0, 4, 5});
  REQUIRE(mesh.normals.perCorner());
  CHECK(mesh.normals.values[mesh.normals.indices[0]] == Vec3f(0, 0, 1));
  CHECK(mesh.normals.values[mesh.normals.indices[3]] == Vec3f(1, 0, 0));
  CHECK(mesh.normals.values[mesh.normals.indices[5]] == Vec3f(0, 0, 1));
  // The last face gives no normals: it gets its flat normal, so the attribute stays per-corner.
  const Vec3f flat = mesh.normals.values[mesh.normals.indices[6]];
  const Vec3f expected = geri::normalize(geri::cross(mesh.positions[4] - mesh.positions[0], mesh.positions[5] - mesh.positions[0]));
  CHECK(near(flat, expected));
  REQUIRE(mesh.uvs.perCorner());
  CHECK(mesh.uvs.values[mesh.uvs.indices[1]].x == 0.25f);
}

TEST_CASE("OBJ: bad indices are rejected with the face and its line") {
  ScratchDir dir;
  const std::string head = "# header\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  checkRejected(dir.write("range.obj", head + "f 1 2 9\n"), {":6:", "face 1", "vertex index 9", "out of range"});
  checkRejected(dir.write("negative.obj", head + "f -1 -2 -7\n"), {":6:", "face 1", "relative"});
  checkRejected(dir.write("normal.obj", head + "vn 0 0 1\nf 1//1 2//1 3//4\n"), {":7:", "face 1", "normal"});
  checkRejected(dir.write("uv.obj", head + "vt 0 0\nf 1/1 2/-3 3/1\n"), {":7:", "face 1", "texture"});
  checkRejected(dir.write("zero.obj", head + "f 0 1 2\n"), {":6:"});
  checkRejected(dir.write("garbage.obj", head + "f a b c\n"), {":6:"});
  // tinyobjloader would drop faces with fewer than 3 corners silently; they are refused instead
  // (a file cut short in its last face ends in one).
  checkRejected(dir.write("short.obj", head + "f 1 2\nf 1 2 4\n"), {":6:", "face has 2 vertices"});
}

TEST_CASE("OBJ: infinite coordinates name the vertex and its line") {
  ScratchDir dir;
  checkRejected(dir.write("inf.obj", "v 0 0 0\n# note\nv 1 1e999 0\nv 0 1 0\nf 1 2 3\n"), {":3:", "vertex 1"});
}

TEST_CASE("OBJ: nan, inf and other words in coordinates are rejected with their line") {
  ScratchDir dir;
  checkRejected(dir.write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), {":2:", "\"nan\" is not a finite number"});
  checkRejected(dir.write("inf.obj", "v 0 0 0\nv 1 0 0\nvn 0 -inf 0\nf 1 2 1\n"), {":3:", "vn statement", "\"-inf\""});
  checkRejected(dir.write("word.obj", "v 0 0 0\nvt 0.5 half\n"), {":2:", "\"half\""});
  // Comments after coordinates and exponents are fine.
  CHECK(geri::readMesh(dir.write("ok.obj", "v 0 0 0 # origin\nv 1e0 0 0\nv 0 1E+0 0\nf 1 2 3\n")).positions.size() == 3);
}

// A missing MTL file, undefined usemtl names and faces of more than 255 corners are read:
// test_mesh_files.cpp.

TEST_CASE("OBJ: damaged files never crash the reader") {
  ScratchDir dir;
  dir.write("cube.mtl", kCubeMtl);
  checkDamagedCopiesSurvive(dir, "damaged.obj", objCubeWithMaterials());
}

// ---- glTF ----------------------------------------------------------------------------------

TEST_CASE("glTF: node transforms (TRS down a hierarchy) are applied, materials read") {
  ScratchDir dir;
  checkTransformedQuad(geri::readMesh(dir.write("quad.gltf", quadGltf())));
}

TEST_CASE("glTF: a .glb with its buffer in the BIN chunk") {
  ScratchDir dir;
  checkTransformedQuad(geri::readMesh(dir.write("quad.glb", quadGlb())));
}

TEST_CASE("glTF: matrix transforms move positions and bend normals by the inverse transpose") {
  ScratchDir dir;
  GltfOptions options;
  // Column-major: scale y by 2, then move by (1, 2, 3); one root, no default scene.
  options.nodes = R"([{"mesh":0,"matrix":[1,0,0,0, 0,2,0,0, 0,0,1,0, 1,2,3,1]}])";
  options.scene = "";
  // Tilted normals: (0, 1, 1)/sqrt2 in the mesh becomes (0, 1/2, 1) normalised in the world.
  std::string buffer = quadBuffer();
  for (int v = 0; v < 4; ++v) {
    const float n[3] = {0, 0.70710678f, 0.70710678f};
    std::memcpy(&buffer[48 + 12 * size_t(v)], n, sizeof n);
  }
  const std::string json = quadGltfJson(options, R"({"byteLength":)" + std::to_string(buffer.size()) +
                                                     R"(,"uri":"data:application/octet-stream;base64,)" +
                                                     base64(buffer) + "\"}");
  const PolygonMesh mesh = geri::readMesh(dir.write("matrix.gltf", json));
  REQUIRE(mesh.positions.size() == 4);
  CHECK(near(mesh.positions[2], Vec3f(2, 4, 3)));
  const Vec3f expected = geri::normalize(Vec3f(0, 0.5f, 1));
  for (const Vec3f& n : mesh.normals.values) CHECK(near(n, expected));
}

TEST_CASE("glTF: a mirroring transform reverses the winding") {
  ScratchDir dir;
  GltfOptions options;
  options.nodes = R"([{"mesh":0,"scale":[-1,1,1]}])";
  const PolygonMesh mesh = geri::readMesh(dir.write("mirror.gltf", quadGltf(options)));
  CHECK(mesh.faceIndices == std::vector<uint32_t>{0, 2, 1, 0, 3, 2});
  CHECK(near(mesh.positions[1], Vec3f(-1, 0, 0)));
}

TEST_CASE("glTF: a mesh used by two nodes is instanced twice") {
  ScratchDir dir;
  GltfOptions options;
  options.nodes = R"([{"children":[1,2]},{"mesh":0},{"mesh":0,"translation":[0,0,5]}])";
  const PolygonMesh mesh = geri::readMesh(dir.write("two.gltf", quadGltf(options)));
  CHECK(mesh.positions.size() == 8);
  CHECK(mesh.faceCount() == 4);
  CHECK(near(mesh.positions[6], Vec3f(1, 1, 5)));
  CHECK(mesh.faceIndices[6] == 4);
}

TEST_CASE("glTF: bad accessors, indices, modes and hierarchies are InputErrors naming the part") {
  ScratchDir dir;
  GltfOptions tooMany;
  tooMany.positionCount = 400;
  checkRejected(dir.write("count.gltf", quadGltf(tooMany)), {"accessor 0", "out of range", "buffer view 0"});
  checkRejected(dir.write("count.glb", quadGlb(tooMany)), {"accessor 0", "out of range"});

  GltfOptions badIndex;
  badIndex.lastIndex = 7;
  checkRejected(dir.write("index.gltf", quadGltf(badIndex)), {"accessor 3", "index 7", "out of range"});

  GltfOptions lines;
  lines.mode = 1;
  checkRejected(dir.write("lines.gltf", quadGltf(lines)), {"mesh 0 ('quad') primitive 0", "mode 1"});

  GltfOptions stride;
  stride.normalsStride = R"(,"byteStride":4)";
  checkRejected(dir.write("stride.gltf", quadGltf(stride)), {"accessor 1", "byteStride"});

  GltfOptions cycle;
  cycle.nodes = R"([{"children":[1]},{"mesh":0,"children":[0]}])";
  checkRejected(dir.write("cycle.gltf", quadGltf(cycle)), {"node 0"});

  GltfOptions missingMesh;
  missingMesh.nodes = R"([{"mesh":3}])";
  checkRejected(dir.write("mesh.gltf", quadGltf(missingMesh)), {"node 0", "mesh 3"});

  // The buffer holds fewer bytes than the buffer views claim.
  std::string shortBuffer = quadGltf();
  const std::string declared = R"("byteLength":140)";
  const std::string data = "base64," + base64(quadBuffer());
  shortBuffer.replace(shortBuffer.find(data), data.size(), "base64," + base64(quadBuffer().substr(0, 100)));
  shortBuffer.replace(shortBuffer.find(declared), declared.size(), R"("byteLength":100)");
  checkRejected(dir.write("short.gltf", shortBuffer), {"accessor"});

  // Offsets and counts chosen to overflow naive bounds arithmetic.
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {R"("componentType":5126,"count":4,"type":"VEC3","min")",
            R"("byteOffset":18446744073709551600,"componentType":5126,"count":4,"type":"VEC3","min")"},
           {R"("count":4,"type":"VEC2")", R"("count":1537228672809129302,"type":"VEC2")"},
           {R"("byteOffset":96,"byteLength":32)", R"("byteOffset":18446744073709551610,"byteLength":32)"},
           {R"("byteOffset":128,"byteLength":12)", R"("byteOffset":128,"byteLength":18446744073709551610)"}}) {
    std::string hostile = quadGltf();
    hostile.replace(hostile.find(from), from.size(), to);
    checkSurvives(dir.write("hostile.gltf", hostile));
    CHECK(errorOf(dir.path("hostile.gltf")) != "<no error>");
  }

  checkRejected(dir.write("json.gltf", "{\"asset\": "), {});
  const std::string glb = quadGlb();
  checkRejected(dir.write("truncated.glb", glb.substr(0, glb.size() - 10)), {});
}

TEST_CASE("glTF: damaged files never crash the reader") {
  ScratchDir dir;
  checkDamagedCopiesSurvive(dir, "damaged.glb", quadGlb());
  checkDamagedCopiesSurvive(dir, "damaged.gltf", quadGltf());
}

// ---- Real models -----------------------------------------------------------------------------

TEST_CASE("real models: the Stanford bunny (OFF) and the armadillo (OBJ)") {
  const std::string data = dataDirectory();
  if (data.empty()) FAIL("GERI_TEST_DATA_DIR is not defined for this test target");
  const PolygonMesh bunny = geri::readMesh(data + "/meshes/bunny.off");
  CHECK(bunny.positions.size() == 3485);
  CHECK(bunny.faceCount() == 6966);
  CHECK(bunny.cornerCount() == 3 * 6966);

  const PolygonMesh armadillo = geri::readMesh(data + "/meshes/armadillo.obj");
  CHECK(armadillo.positions.size() == 43243);
  CHECK(armadillo.faceCount() == 86482);
  CHECK(armadillo.cornerCount() == 3 * 86482);
  CHECK(armadillo.faceMaterials.empty());
}

}  // TEST_SUITE
