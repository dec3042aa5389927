// Scene loading with and without the geometry cache (scene/src/geometry_cache.h), as a farm
// task pays it once per chunk: one object whose geometry stage is Loop subdivision (2 levels),
// QEM simplification to half and the curvature op, on a mesh file.
//
// "no cache": loadScene as a plain render does it. "miss": with an empty cache folder (the
// stage runs and its result is written). "hit": the entry is there (the mesh file is still read
// and hashed; the ops are skipped). Median of interleaved repeats, wall-clock.
//
//   build/bin/bench_geometry_cache [--mesh FILE] [--repeats K]
#include "geri/scene/load_scene.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace geri;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

namespace {

double secondsOf(const std::function<void()>& f) {
  const auto start = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string mesh = std::string(GERI_SOURCE_DIR) + "/tests/data/meshes/bunny.off";
  int repeats = 5;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--mesh") && i + 1 < argc) mesh = fs::absolute(argv[++i]).string();
    else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: bench_geometry_cache [--mesh FILE] [--repeats K]\n");
      return 2;
    }
  }
  const fs::path dir = fs::temp_directory_path() / ("geri_bench_cache_" + std::to_string(std::random_device()()));
  fs::create_directories(dir);
  const std::string scene = (dir / "scene.json").string();
  std::ofstream(scene) << R"({"camera": {"position": [0, 0, 3], "look_at": [0, 0, 0]},
    "lights": [{"type": "point", "position": [2, 2, 2], "intensity": [1, 1, 1]}],
    "materials": {"m": {"kd": [0.8, 0.8, 0.8]}},
    "objects": [{"name": "model", "material": "m", "mesh": ")"
                       << mesh << R"(", "geometry": [{"op": "subdivide", "scheme": "loop", "levels": 2},
      {"op": "simplify", "ratio": 0.5}, {"op": "curvature"}]}]})";

  std::vector<double> plain, miss, hit;
  size_t facesIn = 0, facesOut = 0;
  std::vector<std::string> stages;
  for (int r = 0; r < repeats; ++r) {
    plain.push_back(secondsOf([&] {
      const Scene s = loadScene(scene);
      facesIn = s.geometryStages.front().report.facesIn;
      facesOut = s.geometryStages.back().report.facesOut;
      stages.clear();
      for (const Scene::GeometryStage& g : s.geometryStages)
        stages.push_back(g.report.op + ": " + std::to_string(g.report.seconds) + " s");
    }));
    SceneOptions options;
    options.geometryCache = (dir / ("cache" + std::to_string(r))).string();
    miss.push_back(secondsOf([&] { loadScene(scene, options); }));
    hit.push_back(secondsOf([&] {
      const Scene s = loadScene(scene, options);
      if (s.geometryStages.front().report.details.rfind("cached", 0) != 0) {
        std::fprintf(stderr, "bench_geometry_cache: the second load missed the cache\n");
        std::exit(1);
      }
    }));
  }
  uintmax_t entryBytes = 0;
  for (const auto& e : fs::directory_iterator(dir / "cache0")) entryBytes = fs::file_size(e.path());
  fs::remove_all(dir);

  std::printf("mesh %s: %zu -> %zu faces through subdivide (loop, 2 levels), simplify (qem, 1/2), curvature\n",
              mesh.c_str(), facesIn, facesOut);
  for (const std::string& s : stages) std::printf("  %s\n", s.c_str());
  std::printf("cache entry: %.1f MiB\n", double(entryBytes) / (1 << 20));
  std::printf("loadScene, median of %d:\n", repeats);
  std::printf("  no cache      %8.3f s\n", median(plain));
  std::printf("  cache miss    %8.3f s  (the stage runs, and its result is written)\n", median(miss));
  std::printf("  cache hit     %8.3f s  (%.1fx faster than no cache)\n", median(hit), median(plain) / median(hit));
  return 0;
}
