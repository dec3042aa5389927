// Loading a mesh against the least loading must cost: the bumpy torus (bench_torus.h) written
// as binary PLY, OBJ and glTF (.glb), then per format, interleaved and repeated:
//   bytes  the file read into memory (one read of the whole file, from the page cache)
//   BVH    one Embree build of its triangles (MEDIUM quality and copied buffers, as geri builds)
//   read   geri's readMesh (parse into a PolygonMesh)
//   load   read + prepareMesh (validation with the safe repairs) + toTriangleMesh: everything a
//          render does to a mesh file before its BVH
// and prints the medians and load / (bytes + BVH), issue 22's loading figure (goal ≤ 2).
//
//   build/bin/bench_load [--triangles T] [--repeats K] [--formats ply,obj,glb] [--threads N]
#include "bench_torus.h"
#include "geri/geometry/mesh_io.h"
#include "geri/geometry/mesh_ops.h"
#include "geri/geometry/mesh_write.h"
#include "geri/geometry/pipeline.h"

#include <embree3/rtcore.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace geri;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double readBytes(const std::string& path) {
  const auto t = Clock::now();
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  std::vector<char> bytes(size_t(in.tellg()));
  in.seekg(0);
  in.read(bytes.data(), std::streamsize(bytes.size()));
  const double s = since(t);
  if (!in) {
    std::fprintf(stderr, "%s: cannot read\n", path.c_str());
    std::exit(1);
  }
  return s;
}

double buildBvh(RTCDevice device, const TriangleMesh& mesh) {
  const auto t = Clock::now();
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Copied into Embree's own (padded) buffers, as geri's renderer does.
  std::memcpy(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, mesh.positions.size()),
              mesh.positions.data(), mesh.positions.size() * 12);
  std::memcpy(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, mesh.triangleCount()),
              mesh.triangles.data(), mesh.triangleCount() * 12);
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(scene);
  const double s = since(t);
  rtcReleaseScene(scene);
  return s;
}

void append(std::string& out, const void* data, size_t bytes) {
  out.append(static_cast<const char*>(data), bytes);
}

// A binary glTF 2.0 (.glb, glTF 2.0 specification §4.4): one mesh primitive with POSITION,
// NORMAL and 32-bit indices in one buffer; geri writes no glTF of its own.
void writeGlb(const PolygonMesh& mesh, const std::string& path) {
  const TriangleMesh t = toTriangleMesh(mesh);
  Vec3f lo(1e30f), hi(-1e30f);
  for (const Vec3f& p : t.positions) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const size_t n = t.positions.size(), positionBytes = 12 * n, indexBytes = 4 * t.triangles.size();
  std::string bin;
  append(bin, t.positions.data(), positionBytes);
  append(bin, t.normals.data(), positionBytes);
  append(bin, t.triangles.data(), indexBytes);
  char json[2048];
  std::snprintf(json, sizeof json,
                R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
                R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1},"indices":2}]}],)"
                R"("buffers":[{"byteLength":%zu}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":%zu},)"
                R"({"buffer":0,"byteOffset":%zu,"byteLength":%zu},{"buffer":0,"byteOffset":%zu,"byteLength":%zu}],)"
                R"("accessors":[{"bufferView":0,"componentType":5126,"count":%zu,"type":"VEC3","min":[%g,%g,%g],)"
                R"("max":[%g,%g,%g]},{"bufferView":1,"componentType":5126,"count":%zu,"type":"VEC3"},)"
                R"({"bufferView":2,"componentType":5125,"count":%zu,"type":"SCALAR"}]})",
                bin.size(), positionBytes, positionBytes, positionBytes, 2 * positionBytes, indexBytes, n,
                double(lo.x), double(lo.y), double(lo.z), double(hi.x), double(hi.y), double(hi.z), n,
                t.triangles.size());
  std::string text = json;
  while (text.size() % 4) text += ' ';
  while (bin.size() % 4) bin += '\0';
  const uint32_t total = uint32_t(12 + 8 + text.size() + 8 + bin.size());
  const uint32_t header[3] = {0x46546C67u, 2, total}, jsonChunk[2] = {uint32_t(text.size()), 0x4E4F534Au},
                 binChunk[2] = {uint32_t(bin.size()), 0x004E4942u};
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(header), 12);
  out.write(reinterpret_cast<const char*>(jsonChunk), 8);
  out.write(text.data(), std::streamsize(text.size()));
  out.write(reinterpret_cast<const char*>(binChunk), 8);
  out.write(bin.data(), std::streamsize(bin.size()));
}

}  // namespace

int main(int argc, char** argv) {
  int triangles = 1000000, repeats = 3, threads = int(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::string> formats = {"ply", "obj", "glb"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--triangles" && i + 1 < argc) triangles = std::atoi(argv[++i]);
    else if (a == "--repeats" && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
    else if (a == "--threads" && i + 1 < argc) threads = std::max(1, std::atoi(argv[++i]));
    else if (a == "--formats" && i + 1 < argc) {
      formats.clear();
      std::string list = argv[++i];
      for (size_t start = 0; start <= list.size();) {
        const size_t comma = std::min(list.find(',', start), list.size());
        formats.push_back(list.substr(start, comma - start));
        start = comma + 1;
      }
    } else {
      std::fprintf(stderr, "usage: bench_load [--triangles T] [--repeats K] [--formats ply,obj,glb] [--threads N]\n");
      return 2;
    }
  }
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, size_t(threads));
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("geri-bench-load." + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const PolygonMesh torus = bench::bumpyTorusOf(triangles);
  std::printf("bench_load: bumpy torus, %zu triangles, %zu vertices with normals; %d threads, median of %d\n",
              torus.faceCount(), torus.positions.size(), threads, repeats);
  RTCDevice device = rtcNewDevice(("threads=" + std::to_string(threads)).c_str());
  {  // the process's first Embree build pays one-off start-up
    const TriangleMesh warm = toTriangleMesh(torus);
    buildBvh(device, warm);
  }
  std::printf("%-6s %9s %8s %8s %8s %8s %14s\n", "format", "MB", "bytes s", "BVH s", "read s", "load s",
              "load/(bytes+BVH)");
  for (const std::string& format : formats) {
    const std::string path = (dir / ("torus." + format)).string();
    if (format == "glb") writeGlb(torus, path);
    else writeMesh(torus, path);
    std::vector<double> bytes, bvh, read, load;
    for (int r = 0; r < repeats; ++r) {
      bytes.push_back(readBytes(path));
      auto t = Clock::now();
      const PolygonMesh mesh = readMesh(path);
      read.push_back(since(t));
      const TriangleMesh triangleMesh = toTriangleMesh(prepareMesh(mesh, path));
      load.push_back(since(t));
      bvh.push_back(buildBvh(device, triangleMesh));
    }
    const double b = median(bytes), v = median(bvh), rd = median(read), l = median(load);
    std::printf("%-6s %9.1f %8.3f %8.3f %8.3f %8.3f %14.2f\n", format.c_str(),
                double(std::filesystem::file_size(path)) / 1e6, b, v, rd, l, l / (b + v));
    std::filesystem::remove(path);
  }
  rtcReleaseDevice(device);
  std::filesystem::remove_all(dir);
  return 0;
}
