// `geri mesh compare A B`: Metro-style distances between two surfaces (geometry/surface_compare.h).
#pragma once

#include "geri/geometry/mesh.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace geri::cli {

// Adds `compare` under `mesh` and its runner to `runners` (run when that subcommand was parsed).
// readMesh() with what it read past in a valid file printed as warnings (unless `quiet`).
PolygonMesh readMeshFile(const std::string& path, bool quiet);

void addMeshCompareCommand(CLI::App& mesh, std::vector<std::pair<CLI::App*, std::function<int()>>>& runners);

}  // namespace geri::cli
