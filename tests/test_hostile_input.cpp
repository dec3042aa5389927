// Hostile mesh and glTF files (issue 9): truncated, lying, garbled, non-finite, empty,
// non-manifold, enormous in one vertex, and paths that are not files. Each must end in one
// InputError that names the file and says what is wrong and what was expected; never a crash,
// a hang or another exception. The small files are in tests/data/hostile; the large and the
// filesystem-dependent ones are made here, in a scratch directory.
#include "scene_text.h"
#include "geri/core/error.h"
#include "geri/geometry/halfedge_mesh.h"
#include "geri/geometry/mesh_io.h"
#include "geri/geometry/pipeline.h"
#include "geri/scene/load_scene.h"

#include <doctest/doctest.h>

#include "read_mesh_error.h"
#include "scratch_dir.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using geri::InputError;
using geri::PolygonMesh;
using geri::test::ScratchDir;

std::string hostile(const std::string& name) { return std::string(GERI_TEST_DATA_DIR) + "/hostile/" + name; }

std::string readError(const std::string& path) { return geri::test::readMeshError(path); }

void checkMessage(const std::string& message, const std::string& file, std::initializer_list<const char*> parts) {
  INFO("message: " << message);
  CHECK(message.find(file) != std::string::npos);
  for (const char* part : parts) CHECK(message.find(part) != std::string::npos);
}

void checkRejected(const std::string& name, std::initializer_list<const char*> parts) {
  CAPTURE(name);
  checkMessage(readError(hostile(name)), name, parts);
}

// A triangle fan of `spokes` triangles around vertex 0, closed into a disk: vertex 0 has
// degree `spokes`.
PolygonMesh fan(uint32_t spokes) {
  PolygonMesh mesh;
  mesh.positions.emplace_back(0.0f, 0.0f, 0.0f);
  for (uint32_t i = 0; i < spokes; ++i) {
    const float angle = 6.2831853f * float(i) / float(spokes);
    mesh.positions.emplace_back(std::cos(angle), std::sin(angle), 0.0f);
  }
  for (uint32_t i = 0; i < spokes; ++i) {
    mesh.faceSizes.push_back(3);
    mesh.faceIndices.insert(mesh.faceIndices.end(), {0, 1 + i, 1 + (i + 1) % spokes});
  }
  return mesh;
}

// The mesh as a binary little-endian PLY (float x y z, uchar-counted int indices).
std::string binaryPly(const PolygonMesh& mesh) {
  std::string out = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(mesh.positions.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                    std::to_string(mesh.faceCount()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : mesh.positions) out.append(reinterpret_cast<const char*>(&p.x), 3 * sizeof(float));
  size_t corner = 0;
  for (uint32_t size : mesh.faceSizes) {
    out += char(size);
    for (uint32_t k = 0; k < size; ++k, ++corner) {
      const auto index = int32_t(mesh.faceIndices[corner]);
      out.append(reinterpret_cast<const char*>(&index), sizeof index);
    }
  }
  return out;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

TEST_SUITE("hostile_input") {

TEST_CASE("truncated files name the record or header where they end") {
  checkRejected("truncated.obj", {":6:", "face has 2 vertices", "truncated"});
  checkRejected("truncated-ascii.ply", {":22:", "face 4", "truncated"});
  checkRejected("truncated-binary.ply", {"face 4", "truncated"});
  checkRejected("truncated.glb", {"declares 588 bytes but the file has 568", "truncated"});
}

TEST_CASE("wrong magic") {
  checkRejected("wrong-magic.ply", {":1:", "does not start with 'ply'"});
  checkRejected("wrong-magic.glb", {"does not start with 'glTF'"});
}

TEST_CASE("lying headers fail at once, before anything is allocated for them") {
  const auto start = std::chrono::steady_clock::now();
  checkRejected("lying-vertex-count.ply", {":3:", "1000000000000 vertices", "at most 2^32 - 1"});
  CHECK(secondsSince(start) < 1.0);
  checkRejected("chunk-past-end.glb", {"BIN chunk at byte 536 claims 1000000 bytes", "past the end"});

  // A count that fits in 32 bits but not in the file.
  ScratchDir dir;
  std::string ply = binaryPly(fan(3));
  ply.replace(ply.find("element vertex 4\n"), std::strlen("element vertex 4\n"), "element vertex 4000000000\n");
  checkMessage(readError(dir.write("lying.ply", ply)), "lying.ply", {"header declares 4000000000 'vertex' records"});
}

TEST_CASE("indices out of range name the face") {
  checkRejected("index-out-of-range.obj", {":5:", "face 1", "vertex index 4 is out of range"});
  checkRejected("index-out-of-range.ply", {":23:", "face 5", "vertex index 70 is out of range"});
  checkRejected("index-out-of-range.gltf", {"accessor 1", "index 5", "out of range"});
}

TEST_CASE("NaN and infinite numbers, in positions, normals and uvs") {
  checkRejected("nan-vertex.obj", {":3:", "\"nan\" is not a finite number"});
  checkRejected("inf-normal.obj", {"normal 0", "NaN or infinite"});
  checkRejected("inf-uv.obj", {"uv 0", "NaN or infinite"});
  checkRejected("nan-vertex.ply", {"vertex 5", "property 'y' is NaN"});
  checkRejected("inf-vertex.ply", {":12:", "vertex 2", "property 'y' is NaN, infinite"});
  checkRejected("nan-vertex.gltf", {"vertex 2", "NaN or infinite"});
  checkRejected("inf-vertex.gltf", {"vertex 2", "NaN or infinite"});
}

TEST_CASE("empty meshes are refused: nothing downstream can use them") {
  for (const char* name : {"empty.obj", "comments-only.obj", "empty.ply", "empty.gltf"})
    checkRejected(name, {"holds no faces", "at least one face"});
}

TEST_CASE("a non-manifold soup reads, and the geometry stage refuses it naming the edge") {
  const PolygonMesh soup = geri::readMesh(hostile("non-manifold.obj"));
  CHECK(geri::HalfEdgeMesh::validate(soup).nonManifoldEdges == 1);
  std::string message;
  try {
    geri::prepareMesh(soup, "non-manifold.obj");
  } catch (const InputError& e) {
    message = e.what();
  }
  INFO("message: " << message);
  CHECK(message.find("non-manifold.obj") != std::string::npos);
  CHECK(message.find("non-manifold") != std::string::npos);
}

TEST_CASE("a vertex of degree one million: read and validated in linear time") {
  ScratchDir dir;
  const uint32_t spokes = 1'000'000;
  const std::string path = dir.write("fan.ply", binaryPly(fan(spokes)));
  const auto start = std::chrono::steady_clock::now();
  const PolygonMesh mesh = geri::readMesh(path);
  REQUIRE(mesh.faceCount() == spokes);
  geri::MeshValidation validation;
  const PolygonMesh prepared = geri::prepareMesh(mesh, path, &validation);
  CHECK(prepared.faceCount() == spokes);
  CHECK(validation.nonManifoldEdges == 0);
  CHECK(validation.boundaryLoops == 1);
  // Linear work is well under a second here; a quadratic pass over the one-ring would be 10^12.
  const double seconds = secondsSince(start);
  MESSAGE("degree-1e6 fan: read and prepared in " << seconds << " s");
  CHECK(seconds < 20.0);

  // The ops whose work is quadratic in a vertex's faces refuse it, naming the vertex, at once.
  const auto opError = [&](auto op) {
    try {
      op();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  geri::SubdivideOptions butterfly;
  butterfly.scheme = geri::SubdivisionScheme::Butterfly;
  geri::SimplifyOptions half;
  half.ratio = 0.5;
  PolygonMesh annotated = prepared;
  const auto opsStart = std::chrono::steady_clock::now();
  for (const std::string& message :
       {opError([&] { geri::subdivide(prepared, butterfly, path); }),
        opError([&] { geri::simplify(prepared, half, path); }),
        opError([&] { geri::annotateCurvature(annotated, geri::CurvatureOptions{}, path); })}) {
    INFO("message: " << message);
    CHECK(message.find("fan.ply: vertex 0: ") != std::string::npos);
    CHECK(message.find("used by 1000000 faces; expected at most 4096") != std::string::npos);
  }
  CHECK(secondsSince(opsStart) < 10.0);
}

TEST_CASE("UTF-16 text and random bytes given as OBJ, PLY or glTF") {
  checkRejected("utf16.obj", {":1:", "UTF-16 text", "ASCII or UTF-8"});
  checkRejected("utf16.ply", {":1:", "UTF-16 text"});
  checkRejected("utf16.gltf", {"UTF-16 or UTF-32 text", "UTF-8"});
  checkRejected("garbage.obj", {"NUL byte at offset"});
  checkRejected("garbage.ply", {":1:", "does not start with 'ply'"});
  checkRejected("garbage.gltf", {"parse error at line 1, column 1", "expected valid glTF 2.0 JSON"});
  checkRejected("garbage.glb", {"does not start with 'glTF'"});
}

TEST_CASE("paths that are not mesh files: missing, a directory, a symlink loop") {
  ScratchDir dir;
  checkMessage(readError(dir.path("missing.obj")), "missing.obj", {"does not exist"});
  checkMessage(readError(dir.path("no-such-dir/missing.ply")), "missing.ply", {"does not exist"});
  fs::create_directory(dir.path("folder.ply"));
  checkMessage(readError(dir.path("folder.ply")), "folder.ply", {"is a directory"});
  fs::create_symlink(dir.path("loop-b.obj"), dir.path("loop-a.obj"));
  fs::create_symlink(dir.path("loop-a.obj"), dir.path("loop-b.obj"));
  checkMessage(readError(dir.path("loop-a.obj")), "loop-a.obj", {"symbolic links"});
  checkMessage(readError(dir.path("loop-a.obj/x.obj")), "x.obj", {"symbolic links"});
}

TEST_CASE("a file truncated and rewritten while it is read gives a mesh or an InputError, never SIGBUS") {
  // The readers once mapped the file: a truncation while mapped made the next read past the new
  // end a SIGBUS. Now the bytes are read once; whatever length the read sees is parsed.
  ScratchDir dir;
  const std::string bytes = binaryPly(fan(20'000));
  const std::string path = dir.write("changing.ply", bytes);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    while (!stop) {
      fs::resize_file(path, bytes.size() / 3);
      std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
    }
  });
  int meshes = 0, errors = 0;
  for (int i = 0; i < 200; ++i) {
    try {
      meshes += geri::readMesh(path).faceCount() == 20'000 ? 1 : 0;
    } catch (const InputError&) {
      ++errors;
    }
  }
  stop = true;
  writer.join();
  CHECK(meshes + errors == 200);
}

TEST_CASE("a scene naming a hostile mesh says which object asked for it") {
  ScratchDir dir;
  const std::string scene = R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0], "fov_y": 40},
    "objects": [{"name": "m", "mesh": ")" + hostile("truncated-binary.ply") + R"("}]})";
  const std::string message = geri::test::loadTextErrorAt(scene, dir.path("scene.json"));
  INFO("message: " << message);
  CHECK(message.find("truncated-binary.ply") != std::string::npos);
  CHECK(message.find("objects[0]") != std::string::npos);
}

TEST_CASE("a glTF include whose embedded image overruns its buffer (found by fuzz_gltf)") {
  ScratchDir dir;
  dir.write("image.gltf", R"({"asset": {"version": "2.0"},
    "buffers": [{"byteLength": 4, "uri": "data:application/octet-stream;base64,AAAAAA=="}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 100}],
    "images": [{"bufferView": 0, "mimeType": "image/png"}]})");
  const std::string scene = R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0], "fov_y": 40},
    "include": "image.gltf"})";
  const std::string message = geri::test::loadTextErrorAt(scene, dir.path("scene.json"));
  INFO("message: " << message);
  CHECK(message.find("image.gltf") != std::string::npos);
  CHECK(message.find("images[0]: buffer view 0 (bytes 0 + 100) is out of range of buffer 0 (4 bytes)") !=
        std::string::npos);
}

}  // TEST_SUITE
