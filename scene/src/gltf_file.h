// Private to the glTF import (scene/src/gltf_*.cpp): the included file as every part of the
// import sees it (its model, the scene it goes into, its messages, the features it leaves out)
// and the small helpers they share. tinygltf's types are only named here; the .cpp files that
// read them include its header.
#pragma once

#include "geri/core/vec.h"
#include "geri/geometry/gltf_primitive.h"
#include "geri/scene/scene.h"
#include "gltf_import.h"

#include <cstddef>
#include <string>
#include <vector>

namespace tinygltf {
class Model;
}

namespace geri::detail {

// "nodes[3]": the JSON path of an array element, as the include's messages name elements.
std::string gltfIndexed(const std::string& array, size_t i);
// The first three numbers (the caller has checked there are three).
Vec3f gltfVec3(const std::vector<double>& v);

// Features the import leaves out, counted, for one warning per file.
class GltfIgnoredFeatures {
 public:
  void add(const std::string& what, const std::string& unit = "", size_t count = 1);
  // Adds `what` (counted once) unless it is listed already.
  void addOnce(const std::string& what);
  bool empty() const { return entries_.empty(); }
  // "skins (2), morph target weights (1 channel)"
  std::string summary() const;

 private:
  struct Entry {
    std::string what, unit;
    size_t count;
  };
  std::vector<Entry> entries_;
};

// The file being imported. Messages are InputErrors at (the glTF file, the element's JSON path)
// ending with " (included from <scene file> at <key>)".
struct GltfFile {
  GltfFile(const GltfInclude& include, const tinygltf::Model& model, Scene& scene);

  const GltfInclude& include;
  const tinygltf::Model& model;
  Scene& scene;
  gltf::GltfSource source;  // the file's accessors and primitives, and its messages
  GltfIgnoredFeatures ignored;

  std::string fileName() const;  // the glTF file's name without its folder
  [[noreturn]] void fail(const std::string& element, const std::string& problem) const { source.fail(element, problem); }
  void checkIndex(int index, size_t size, const std::string& user, const std::string& what) const {
    source.checkIndex(index, size, user, what);
  }
  // `values` (a node's translation, a light's color, …) has `expected` finite numbers.
  void requireNumbers(const std::vector<double>& values, size_t expected, const std::string& element,
                      const char* what) const;
};

}  // namespace geri::detail
