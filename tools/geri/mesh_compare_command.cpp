#include "mesh_compare_command.h"

#include "geri/geometry/mesh_io.h"
#include "geri/geometry/surface_compare.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

namespace geri::cli {

PolygonMesh readMeshFile(const std::string& path, bool quiet) {
  MeshReadWarnings warnings;
  PolygonMesh mesh = readMesh(path, &warnings);
  if (!quiet)
    for (const std::string& w : warnings) std::fprintf(stderr, "geri: warning: %s\n", w.c_str());
  return mesh;
}

namespace {

struct MeshCompareArguments {
  std::string first, second;
  size_t samples = SurfaceCompareOptions{}.samplesPerSurface;
  unsigned seed = SurfaceCompareOptions{}.seed;
  bool json = false;
};

int runCompare(const MeshCompareArguments& args) {
  const PolygonMesh a = readMeshFile(args.first, false);
  const PolygonMesh b = readMeshFile(args.second, false);
  SurfaceCompareOptions options;
  options.samplesPerSurface = args.samples;
  options.seed = args.seed;
  const auto start = std::chrono::steady_clock::now();
  const SurfaceDistance d = compareSurfaces(a, b, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (args.json) {
    nlohmann::ordered_json out;
    out["a"] = args.first;
    out["b"] = args.second;
    out["samples_per_surface"] = args.samples;
    out["seed"] = args.seed;
    out["diagonal"] = d.diagonal;
    out["hausdorff"] = d.hausdorff;
    out["hausdorff_a_to_b"] = d.forwardHausdorff;
    out["hausdorff_b_to_a"] = d.backwardHausdorff;
    out["rms"] = d.rms;
    out["mean_normal_deviation_degrees"] = d.meanNormalDeviation;
    out["mean_curvature_difference"] = d.meanCurvatureDifference;
    out["seconds"] = seconds;
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s vs %s (%zu area samples per surface plus every vertex, seed %u)\n", args.first.c_str(),
              args.second.c_str(), args.samples, args.seed);
  std::printf("  bounding-box diagonal of A   %g (the unit of the distances below)\n", d.diagonal);
  std::printf("  Hausdorff (symmetric)        %.6g\n", d.hausdorff);
  std::printf("    A to B                     %.6g\n", d.forwardHausdorff);
  std::printf("    B to A                     %.6g\n", d.backwardHausdorff);
  std::printf("  RMS distance                 %.6g\n", d.rms);
  std::printf("  mean normal deviation        %.4g degrees\n", d.meanNormalDeviation);
  std::printf("  mean curvature difference    %.6g (|k1|+|k2|, times the diagonal)\n", d.meanCurvatureDifference);
  std::printf("  in %.3f s\n", seconds);
  return 0;
}

}  // namespace

void addMeshCompareCommand(CLI::App& mesh, std::vector<std::pair<CLI::App*, std::function<int()>>>& runners) {
  auto args = std::make_shared<MeshCompareArguments>();
  CLI::App* cmd = mesh.add_subcommand(
      "compare", "Distances between two surfaces (Metro: Hausdorff, RMS, normal and curvature deviation)");
  cmd->add_option("a", args->first, "Reference mesh (OBJ, PLY, OFF, STL, glTF/GLB); its bounding-box diagonal is the unit")
      ->required();
  cmd->add_option("b", args->second, "Mesh compared with it")->required();
  cmd->add_option("--samples", args->samples, "Area-uniform samples per surface, besides every vertex")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", args->seed, "Seed of the sample positions")->capture_default_str();
  cmd->add_flag("--json", args->json, "Print as JSON");
  runners.push_back({cmd, [args] { return runCompare(*args); }});
}

}  // namespace geri::cli
