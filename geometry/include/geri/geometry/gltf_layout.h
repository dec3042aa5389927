// The glTF 2.0 accessor layout enums (componentType, type) as sizes and names, for the accessor
// reader (geri/geometry/gltf_primitive.h), and a check of the file container (GLB header and
// chunks, or JSON text encoding), for the two loaders of glTF: mesh files
// (geometry/src/io/read_gltf.cpp) and scene includes (scene/src/gltf_import.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace tinygltf {
class Model;
class TinyGLTF;
}  // namespace tinygltf

namespace geri::gltf {

size_t componentBytes(int componentType);            // 0 for an unknown type
std::string componentTypeName(int componentType);    // "UNSIGNED_SHORT", …
int componentsOf(int type);                          // SCALAR 1 … MAT4 16; 0 for an unknown type
std::string typeName(int type);                      // "VEC3", …

// What is wrong with the container of the glTF file at `path`, or "" when nothing is: for a
// .glb (`binary`), the 12-byte header (magic, version 2, total length within the file) and the
// chunk headers (JSON first, every chunk inside the declared length); for JSON, text that is
// not UTF-8 (UTF-16 or UTF-32, which tinygltf would only report as a parse error at 1:1).
// tinygltf checks less and says less ("Invalid glTF binary."), so the readers ask this first.
// It also refuses glTF 1.0 by name (a GLB container of version 1, a JSON asset.version of 1.x,
// or no asset version at all), where tinygltf would report a missing 'asset' or an empty mesh.
std::string containerProblem(const std::string& path, bool binary);

// Loads the file into `model` as tinygltf::TinyGLTF::LoadASCIIFromFile / LoadBinaryFromFile do
// (`loader` set up by the caller), except that a meshopt fallback buffer without data
// (EXT_meshopt_compression, "Fallback buffers": `"fallback": true` and no uri), which tinygltf
// refuses, is loaded as a buffer with no bytes.
bool loadModel(tinygltf::TinyGLTF& loader, tinygltf::Model& model, std::string& errors, std::string& warnings,
               const std::string& path, bool binary);

}  // namespace geri::gltf
