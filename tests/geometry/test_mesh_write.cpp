// writeMesh() round trips through readMesh() for every format, the PLY vertex split for
// per-corner attributes, extra per-vertex scalars (checked by parsing the file here, since
// readMesh() does not keep them), and failed writes that must leave nothing behind.
#include "geri/core/error.h"
#include "geri/geometry/mesh_io.h"
#include "geri/geometry/mesh_write.h"

#include <doctest/doctest.h>

#include "scratch_dir.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using geri::InputError;
using geri::MeshWriteOptions;
using geri::PolygonMesh;
using geri::RuntimeError;
using geri::Vec2f;
using geri::Vec3f;
using geri::VertexAttribute;

using geri::test::ScratchDir;

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) names.push_back(entry.path().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A cube with four quads and four triangles (two faces split), values that do not print
// exactly in few digits, per-vertex normals and UVs.
PolygonMesh mixedCube() {
  PolygonMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.emplace_back((i & 1 ? 1.0f : -1.0f) * 0.1f, (i & 2 ? 1.0f : -1.0f) / 3.0f,
                             i & 4 ? 1234.5678f : -1e-7f);
  const std::vector<std::vector<uint32_t>> faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                    {2, 6, 7, 3}, {0, 4, 6},    {0, 6, 2},
                                                    {1, 3, 7},    {1, 7, 5}};
  for (const auto& f : faces) {
    m.faceSizes.push_back(uint32_t(f.size()));
    m.faceIndices.insert(m.faceIndices.end(), f.begin(), f.end());
  }
  for (size_t i = 0; i < m.positions.size(); ++i) {
    m.normals.values.push_back(Vec3f(float(i) / 7.0f, -0.3f, std::sqrt(2.0f)));
    m.uvs.values.emplace_back(float(i) / 9.0f, 1.0f - float(i) / 11.0f);
  }
  return m;
}

// The same cube with per-corner normals (flat per face) and per-corner UVs (each face its own
// chart): PLY has to split every vertex.
PolygonMesh mixedCubePerCorner() {
  PolygonMesh m = mixedCube();
  m.normals.clear();
  m.uvs.clear();
  size_t corner = 0;
  for (size_t f = 0; f < m.faceSizes.size(); ++f) {
    m.normals.values.push_back(Vec3f(float(f), 1.0f / 3.0f, -1.0f));
    for (uint32_t k = 0; k < m.faceSizes[f]; ++k, ++corner) {
      m.normals.indices.push_back(uint32_t(f));
      m.uvs.indices.push_back(uint32_t(m.uvs.values.size()));
      m.uvs.values.emplace_back(float(f) / 8.0f, float(k) / 7.0f);
    }
  }
  // Vertex 0's corners in face 0 and face 4 (the first triangle) share a normal and a UV, so
  // they stay one vertex.
  for (size_t c = 16; c < 19; ++c) m.normals.indices[c] = 0;
  m.uvs.indices[16] = m.uvs.indices[0];
  return m;
}

template <class T>
T valueAt(const geri::CornerAttribute<T>& a, const PolygonMesh& m, size_t corner) {
  return a.perCorner() ? a.values[a.indices[corner]] : a.values[m.faceIndices[corner]];
}

bool equal(const Vec2f& a, const Vec2f& b) { return a.x == b.x && a.y == b.y; }

// Same faces, and the same position, normal and UV at every corner (however they are indexed).
void checkSameCorners(const PolygonMesh& a, const PolygonMesh& b) {
  REQUIRE(a.faceSizes == b.faceSizes);
  REQUIRE(a.faceIndices.size() == b.faceIndices.size());
  REQUIRE(a.normals.empty() == b.normals.empty());
  REQUIRE(a.uvs.empty() == b.uvs.empty());
  for (size_t c = 0; c < a.faceIndices.size(); ++c) {
    INFO("corner " << c);
    CHECK(a.positions[a.faceIndices[c]] == b.positions[b.faceIndices[c]]);
    if (!a.normals.empty()) CHECK(valueAt(a.normals, a, c) == valueAt(b.normals, b, c));
    if (!a.uvs.empty()) CHECK(equal(valueAt(a.uvs, a, c), valueAt(b.uvs, b, c)));
  }
}

// The vertex records of a PLY this writer produced (all float properties), by property name.
struct PlyVertices {
  std::vector<std::string> names;
  std::vector<std::vector<float>> columns;
  std::string header;
};

PlyVertices parsePlyVertices(const std::string& path) {
  const std::string bytes = readBytes(path);
  const size_t end = bytes.find("end_header\n");
  REQUIRE(end != std::string::npos);
  PlyVertices out;
  out.header = bytes.substr(0, end + 11);
  std::istringstream header(out.header);
  std::string line;
  size_t count = 0;
  bool inVertex = false, binary = false;
  while (std::getline(header, line)) {
    std::istringstream words(line);
    std::string keyword, a, b;
    words >> keyword >> a >> b;
    if (keyword == "format") binary = a == "binary_little_endian";
    if (keyword == "element") {
      inVertex = a == "vertex";
      if (inVertex) count = std::stoul(b);
    }
    if (keyword == "property" && inVertex) {
      REQUIRE(a == "float");
      out.names.push_back(b);
    }
  }
  out.columns.assign(out.names.size(), std::vector<float>(count));
  if (binary) {
    const char* p = bytes.data() + end + 11;
    REQUIRE(bytes.size() >= end + 11 + count * out.names.size() * 4);
    for (size_t v = 0; v < count; ++v)
      for (size_t k = 0; k < out.names.size(); ++k, p += 4) std::memcpy(&out.columns[k][v], p, 4);
  } else {
    std::istringstream body(bytes.substr(end + 11));
    for (size_t v = 0; v < count; ++v)
      for (size_t k = 0; k < out.names.size(); ++k) body >> out.columns[k][v];
  }
  return out;
}

size_t columnOf(const PlyVertices& ply, const std::string& name) {
  for (size_t k = 0; k < ply.names.size(); ++k)
    if (ply.names[k] == name) return k;
  FAIL("no vertex property " << name);
  return 0;
}

}  // namespace

TEST_SUITE("mesh_write") {

TEST_CASE("OBJ round trip keeps positions, faces, normals and UVs") {
  ScratchDir dir;
  for (const PolygonMesh& mesh : {mixedCube(), mixedCubePerCorner()}) {
    const std::string path = dir.path("cube.obj");
    geri::writeMesh(mesh, path);
    const PolygonMesh back = geri::readMesh(path);
    CHECK(back.positions == mesh.positions);
    CHECK(back.faceIndices == mesh.faceIndices);
    checkSameCorners(mesh, back);
    // Per-corner indexing survives as it was (OBJ has it natively).
    if (mesh.uvs.perCorner()) CHECK(back.uvs.indices == mesh.uvs.indices);
  }
}

TEST_CASE("OBJ with only normals or only UVs") {
  ScratchDir dir;
  PolygonMesh normalsOnly = mixedCube();
  normalsOnly.uvs.clear();
  PolygonMesh uvsOnly = mixedCube();
  uvsOnly.normals.clear();
  for (const PolygonMesh& mesh : {normalsOnly, uvsOnly}) {
    const std::string path = dir.path("m.obj");
    geri::writeMesh(mesh, path);
    checkSameCorners(mesh, geri::readMesh(path));
  }
  const std::string text = readBytes(dir.path("m.obj"));
  CHECK(text.find("f 1/1 3/3 4/4 2/2\n") != std::string::npos);
  geri::writeMesh(normalsOnly, dir.path("n.obj"));
  CHECK(readBytes(dir.path("n.obj")).find("f 1//1 3//3 4//4 2//2\n") != std::string::npos);
}

TEST_CASE("PLY round trip, binary and ASCII, per-vertex attributes unchanged") {
  ScratchDir dir;
  for (bool binary : {true, false}) {
    CAPTURE(binary);
    MeshWriteOptions options;
    options.binary = binary;
    const PolygonMesh mesh = mixedCube();
    const std::string path = dir.path("cube.ply");
    geri::writeMesh(mesh, path, options);
    CHECK(readBytes(path).find(binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n") !=
          std::string::npos);
    const PolygonMesh back = geri::readMesh(path);
    CHECK(back.positions == mesh.positions);
    CHECK(back.faceSizes == mesh.faceSizes);
    CHECK(back.faceIndices == mesh.faceIndices);
    CHECK(back.normals.values == mesh.normals.values);
    CHECK_FALSE(back.normals.perCorner());
    REQUIRE(back.uvs.values.size() == mesh.uvs.values.size());
    for (size_t i = 0; i < mesh.uvs.values.size(); ++i) CHECK(equal(back.uvs.values[i], mesh.uvs.values[i]));

    PolygonMesh bare = mesh;
    bare.normals.clear();
    bare.uvs.clear();
    geri::writeMesh(bare, path, options);
    const PolygonMesh bareBack = geri::readMesh(path);
    CHECK(bareBack.positions == bare.positions);
    CHECK(bareBack.faceIndices == bare.faceIndices);
    CHECK(bareBack.normals.empty());
    CHECK(bareBack.uvs.empty());
  }
}

TEST_CASE("PLY splits vertices where per-corner attributes differ and keeps polygons") {
  ScratchDir dir;
  for (bool binary : {true, false}) {
    CAPTURE(binary);
    MeshWriteOptions options;
    options.binary = binary;
    const PolygonMesh mesh = mixedCubePerCorner();
    const std::string path = dir.path("split.ply");
    geri::writeMesh(mesh, path, options);
    const PolygonMesh back = geri::readMesh(path);
    checkSameCorners(mesh, back);
    // Every corner has its own normal and UV except the one shared pair: one vertex fewer
    // than corners.
    CHECK(back.positions.size() == mesh.faceIndices.size() - 1);
    CHECK_FALSE(back.uvs.perCorner());
  }
}

TEST_CASE("PLY vertex attributes are named in the header and hold their values") {
  ScratchDir dir;
  for (PolygonMesh mesh : {mixedCube(), mixedCubePerCorner()}) {
    for (bool binary : {true, false}) {
      CAPTURE(binary);
      std::vector<float> mean, gauss;
      for (size_t v = 0; v < mesh.positions.size(); ++v) {
        mean.push_back(float(v) * 0.125f - 1.0f / 3.0f);
        gauss.push_back(std::ldexp(1.0f + float(v), -30));
      }
      std::vector<float> direction;
      for (size_t v = 0; v < mesh.positions.size(); ++v) direction.insert(direction.end(), {float(v), 0.5f, -float(v)});
      mesh.vertexAttributes = {{"curvature:mean", 1, mean}, {"curvature:gauss", 1, gauss}, {"dir", 3, direction}};
      MeshWriteOptions options;
      options.binary = binary;
      const std::string path = dir.path("fields.ply");
      geri::writeMesh(mesh, path, options);

      const PlyVertices ply = parsePlyVertices(path);
      CHECK(ply.header.find("property float curvature:mean\nproperty float curvature:gauss\nproperty float dir_x\n"
                            "property float dir_y\nproperty float dir_z\n") != std::string::npos);
      const size_t dx = columnOf(ply, "dir_x"), dz = columnOf(ply, "dir_z");
      const size_t x = columnOf(ply, "x"), y = columnOf(ply, "y"), z = columnOf(ply, "z");
      const size_t m = columnOf(ply, "curvature:mean"), g = columnOf(ply, "curvature:gauss");
      // Each written vertex carries the scalars of the mesh vertex at its position (split
      // vertices repeat them); the cube's positions are distinct, so position finds the vertex.
      for (size_t w = 0; w < ply.columns[x].size(); ++w) {
        const Vec3f p(ply.columns[x][w], ply.columns[y][w], ply.columns[z][w]);
        size_t source = mesh.positions.size();
        for (size_t v = 0; v < mesh.positions.size(); ++v)
          if (mesh.positions[v] == p) source = v;
        REQUIRE(source < mesh.positions.size());
        CHECK(ply.columns[m][w] == mean[source]);
        CHECK(ply.columns[g][w] == gauss[source]);
        CHECK(ply.columns[dx][w] == float(source));
        CHECK(ply.columns[dz][w] == -float(source));
      }
      // readMesh still reads the file (it steps over unknown properties).
      PolygonMesh plain = mesh;
      plain.vertexAttributes.clear();
      checkSameCorners(plain, geri::readMesh(path));
    }
  }
}

TEST_CASE("OFF round trip keeps positions and faces only") {
  ScratchDir dir;
  const PolygonMesh mesh = mixedCube();
  const std::string path = dir.path("Cube.OFF");
  geri::writeMesh(mesh, path);
  const PolygonMesh back = geri::readMesh(path);
  CHECK(back.positions == mesh.positions);
  CHECK(back.faceSizes == mesh.faceSizes);
  CHECK(back.faceIndices == mesh.faceIndices);
  CHECK(back.normals.empty());
  CHECK(back.uvs.empty());
}

TEST_CASE("faces with more than 255 corners and empty meshes") {
  ScratchDir dir;
  PolygonMesh disk;
  disk.faceSizes.push_back(300);
  for (uint32_t i = 0; i < 300; ++i) {
    const float a = float(i) * 6.2831853f / 300.0f;
    disk.positions.emplace_back(std::cos(a), std::sin(a), 0.0f);
    disk.faceIndices.push_back(i);
  }
  // (OBJ can hold it too, but tinyobjloader, behind readMesh, cannot read faces that large.)
  for (const char* name : {"disk.ply", "disk.off"}) {
    CAPTURE(name);
    geri::writeMesh(disk, dir.path(name));
    const PolygonMesh back = geri::readMesh(dir.path(name));
    CHECK(back.faceSizes == disk.faceSizes);
    CHECK(back.faceIndices == disk.faceIndices);
  }
  geri::writeMesh(disk, dir.path("disk.obj"));
  CHECK(readBytes(dir.path("disk.obj")).find("\nf 1 2 3 4 ") != std::string::npos);
  for (const char* name : {"empty.ply", "empty.obj", "empty.off"}) {
    CAPTURE(name);
    geri::writeMesh(PolygonMesh{}, dir.path(name));
    CHECK(fs::exists(dir.path(name)));
  }
}

TEST_CASE("missing parent folders are created and existing files replaced") {
  ScratchDir dir;
  const std::string path = dir.path("a/b/c/cube.ply");
  geri::writeMesh(mixedCube(), path);
  CHECK(geri::readMesh(path).positions.size() == 8);
  PolygonMesh smaller = mixedCube();
  smaller.positions.resize(4);
  smaller.faceSizes = {3};
  smaller.faceIndices = {0, 1, 2};
  smaller.normals.clear();
  smaller.uvs.clear();
  geri::writeMesh(smaller, path);
  CHECK(geri::readMesh(path).positions.size() == 4);
  // No temporary files left beside it.
  CHECK(listing(dir.path("a/b/c")) == std::vector<std::string>{path});
}

TEST_CASE("a failing write throws RuntimeError naming the path and leaves nothing behind") {
  ScratchDir dir;
  {
    std::ofstream(dir.path("plain-file")) << "not a folder";
  }
  const auto before = listing(dir.root());
  const std::string underFile = dir.path("plain-file/sub/mesh.ply");
  try {
    geri::writeMesh(mixedCube(), underFile);
    FAIL("no error");
  } catch (const RuntimeError& e) {
    CHECK(std::string(e.what()).find(underFile) != std::string::npos);
  }
  CHECK(listing(dir.root()) == before);
  CHECK(readBytes(dir.path("plain-file")) == "not a folder");

  // The target is a folder: writing succeeds, moving into place fails, the temporary goes.
  fs::create_directories(dir.path("taken.obj/inside"));
  const auto beforeFolder = listing(dir.root());
  CHECK_THROWS_AS(geri::writeMesh(mixedCube(), dir.path("taken.obj")), RuntimeError);
  CHECK(listing(dir.root()) == beforeFolder);
}

TEST_CASE("bad requests are InputErrors naming the path") {
  ScratchDir dir;
  const PolygonMesh mesh = mixedCube();
  const auto messageOf = [&](const std::string& path, const std::vector<VertexAttribute>& attributes) -> std::string {
    try {
      PolygonMesh withAttributes = mesh;
      withAttributes.vertexAttributes = attributes;
      geri::writeMesh(withAttributes, path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "<no InputError>";
  };
  const std::string unknown = dir.path("mesh.3mf");
  CHECK(messageOf(unknown, {}).find(unknown) != std::string::npos);
  CHECK(messageOf(unknown, {}).find("'.3mf'") != std::string::npos);
  CHECK(messageOf(unknown, {}).find(".obj, .ply, .off, .stl") != std::string::npos);
  CHECK(messageOf(dir.path("mesh"), {}).find("no extension") != std::string::npos);

  const std::vector<float> values(mesh.positions.size(), 1.0f), short_(3, 1.0f);
  using Attributes = std::vector<VertexAttribute>;
  const Attributes good = {{"k", 1, values}};
  CHECK(messageOf(dir.path("mesh.obj"), good).find("only be written to PLY") != std::string::npos);
  CHECK(messageOf(dir.path("mesh.off"), good).find("only be written to PLY") != std::string::npos);
  CHECK(messageOf(dir.path("mesh.stl"), good).find("only be written to PLY") != std::string::npos);
  for (const Attributes& bad : {Attributes{{"k", 1, short_}}, Attributes{{"", 1, values}}, Attributes{{"two words", 1, values}},
                                Attributes{{"x", 1, values}}, Attributes{{"k", 1, values}, {"k", 1, values}},
                                Attributes{{"k", 2, values}}}) {
    CAPTURE(bad.front().name);
    const std::string message = messageOf(dir.path("mesh.ply"), bad);
    CHECK(message.find("attribute") != std::string::npos);
    CHECK(message.find(dir.path("mesh.ply")) != std::string::npos);
  }
  PolygonMesh broken = mesh;
  broken.faceIndices[2] = 99;
  CHECK_THROWS_AS(geri::writeMesh(broken, dir.path("broken.ply")), InputError);
  CHECK(listing(dir.root()).empty());
}

TEST_CASE("binary PLY of a large mesh is written quickly") {
  // 1M triangles on a grid; the budget is for optimised builds (the 5M-face figure is in the
  // report): building the bytes is one pass, the write one fwrite.
  const int n = 708;
  PolygonMesh grid;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) grid.positions.emplace_back(float(i), float(j), float((i * j) % 7));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
      grid.faceIndices.insert(grid.faceIndices.end(), {a, b, d, a, d, c});
      grid.faceSizes.insert(grid.faceSizes.end(), {3, 3});
    }
  ScratchDir dir;
  const auto start = std::chrono::steady_clock::now();
  geri::writeMesh(grid, dir.path("grid.ply"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  MESSAGE("binary PLY, " << grid.faceCount() << " triangles: " << seconds << " s");
  const PolygonMesh back = geri::readMesh(dir.path("grid.ply"));
  CHECK(back.positions == grid.positions);
  CHECK(back.faceIndices == grid.faceIndices);
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
  CHECK(seconds < 1.0);  // ~20x the expected time: only a gross regression trips it
#endif
}

}  // TEST_SUITE
