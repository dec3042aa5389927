// The glTF 2.0 accessor layout enums (componentType, type) as sizes and names, for the two
// readers of glTF: mesh files (geometry/src/io/read_gltf.cpp) and scene includes
// (scene/src/gltf_import.cpp).
#pragma once

#include <cstddef>
#include <string>

namespace geri::gltf {

size_t componentBytes(int componentType);            // 0 for an unknown type
std::string componentTypeName(int componentType);    // "UNSIGNED_SHORT", …
int componentsOf(int type);                          // SCALAR 1 … MAT4 16; 0 for an unknown type
std::string typeName(int type);                      // "VEC3", …

}  // namespace geri::gltf
