// KHR_draco_mesh_compression: a primitive's Draco stream decoded with Draco's decoder into the
// byte layout its accessors declare, for the accessor reader (gltf_primitive.cpp). Draco's
// headers stay in gltf_draco.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace geri::gltf {

// One attribute wanted from the stream: the extension's unique id for it, and the accessor's
// element layout (components per vertex, glTF componentType) the bytes are to have.
struct DracoAttributeRequest {
  uint32_t uniqueId = 0;
  int components = 0;
  int componentType = 0;
};

struct DracoPrimitive {
  size_t pointCount = 0;
  std::vector<uint32_t> corners;                     // three point indices per face
  std::vector<std::vector<unsigned char>> attributes;  // per request: pointCount elements, tightly packed
};

// Decodes a Draco mesh from `bytes`. Returns what is wrong ("" when nothing is): a stream Draco
// refuses (truncated, corrupt, a point cloud), an id the stream lacks, or an attribute whose
// component count differs from the request's or that cannot convert to its component type.
std::string decodeDraco(const unsigned char* bytes, size_t size, const std::vector<DracoAttributeRequest>& requests,
                        DracoPrimitive& result);

}  // namespace geri::gltf
