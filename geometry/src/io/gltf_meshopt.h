// EXT_meshopt_compression: a buffer view's bytes decoded from its compressed source with
// meshoptimizer's decoders, for the accessor reader (gltf_primitive.cpp), which then reads
// them as it reads any buffer view.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace geri::gltf {

// The extension names this decoder reads: EXT_meshopt_compression, and KHR_meshopt_compression
// (the same bufferView object under the Khronos name).
extern const char* const kMeshoptExtensions[2];

// The extension object of a buffer view, as the file has it.
struct MeshoptView {
  size_t byteStride = 0;
  size_t count = 0;
  std::string mode;               // ATTRIBUTES, TRIANGLES or INDICES
  std::string filter = "NONE";    // NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL
};

// At most this many decoded bytes per compressed byte: meshoptimizer's codecs spend at least
// 2 bits per 16 vertex bytes (vertex codec) and a byte per triangle or index, so a valid stream
// stays far below it, and a hostile count cannot make the reader allocate more than that.
constexpr size_t kMaxMeshoptExpansion = 256;

// Decodes `compressed` into `decoded` (count × byteStride bytes, filter applied). Returns what
// is wrong ("" when nothing is): a mode, filter or stride the extension does not allow, or a
// stream meshoptimizer refuses. Preconditions meshoptimizer only asserts are checked first.
std::string decodeMeshopt(const unsigned char* compressed, size_t compressedBytes, const MeshoptView& view,
                          std::vector<unsigned char>& decoded);

}  // namespace geri::gltf
