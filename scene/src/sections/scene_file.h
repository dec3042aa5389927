// Private to the scene loader: the scene file a section reads from, named in messages that
// point outside the file (a mesh's own error, the geometry stage's) and anchoring its relative
// paths.
#pragma once

#include <filesystem>
#include <string>
#include <utility>

namespace geri::detail {

struct SceneFile {
  explicit SceneFile(std::string filePath)
      : path(std::move(filePath)), folder(std::filesystem::path(path).parent_path()) {}

  // A path as written in the scene file: absolute as it is, else relative to the file's folder.
  std::string resolve(const std::string& relative) const {
    const std::filesystem::path p(relative);
    return p.is_absolute() ? p.string() : (folder / p).lexically_normal().string();
  }

  std::string path;
  std::filesystem::path folder;
};

}  // namespace geri::detail
