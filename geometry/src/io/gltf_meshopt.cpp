#include "gltf_meshopt.h"

#include <meshoptimizer.h>

namespace geri::gltf {

const char* const kMeshoptExtensions[2] = {"EXT_meshopt_compression", "KHR_meshopt_compression"};

std::string decodeMeshopt(const unsigned char* compressed, size_t compressedBytes, const MeshoptView& view,
                          std::vector<unsigned char>& decoded) {
  const size_t stride = view.byteStride, count = view.count;
  // The extension's constraints on byteStride and count per mode (EXT_meshopt_compression, "Mode").
  if (view.mode == "ATTRIBUTES") {
    if (stride == 0 || stride % 4 != 0 || stride > 256)
      return "byteStride " + std::to_string(stride) + " for mode ATTRIBUTES; expected a multiple of 4 up to 256";
  } else if (view.mode == "TRIANGLES" || view.mode == "INDICES") {
    if (stride != 2 && stride != 4)
      return "byteStride " + std::to_string(stride) + " for mode " + view.mode + "; expected 2 or 4";
    if (view.mode == "TRIANGLES" && count % 3 != 0)
      return "count " + std::to_string(count) + " for mode TRIANGLES; expected a multiple of 3";
  } else {
    return "mode '" + view.mode + "'; expected ATTRIBUTES, TRIANGLES or INDICES";
  }
  if (view.filter != "NONE") {
    if (view.mode != "ATTRIBUTES") return "filter " + view.filter + " with mode " + view.mode + "; expected NONE";
    if (view.filter == "OCTAHEDRAL") {
      if (stride != 4 && stride != 8) return "byteStride " + std::to_string(stride) + " for filter OCTAHEDRAL; expected 4 or 8";
    } else if (view.filter == "QUATERNION") {
      if (stride != 8) return "byteStride " + std::to_string(stride) + " for filter QUATERNION; expected 8";
    } else if (view.filter != "EXPONENTIAL") {  // EXPONENTIAL: any multiple of 4, checked above
      return "filter '" + view.filter + "'; expected NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL";
    }
  }
  if (count != 0 && stride > (compressedBytes * kMaxMeshoptExpansion) / count)
    return std::to_string(count) + " elements of " + std::to_string(stride) + " bytes from " +
           std::to_string(compressedBytes) + " compressed bytes is more than " + std::to_string(kMaxMeshoptExpansion) +
           " times their size; the stream is corrupt";

  decoded.assign(count * stride, 0);
  if (count == 0) return "";
  int status = 0;
  if (view.mode == "ATTRIBUTES")
    status = meshopt_decodeVertexBuffer(decoded.data(), count, stride, compressed, compressedBytes);
  else if (view.mode == "TRIANGLES")
    status = meshopt_decodeIndexBuffer(decoded.data(), count, stride, compressed, compressedBytes);
  else
    status = meshopt_decodeIndexSequence(decoded.data(), count, stride, compressed, compressedBytes);
  if (status != 0) {
    decoded.clear();
    return "meshoptimizer cannot decode the " + view.mode + " stream (error " + std::to_string(status) +
           "); the compressed data is corrupt or truncated";
  }
  if (view.filter == "OCTAHEDRAL") meshopt_decodeFilterOct(decoded.data(), count, stride);
  if (view.filter == "QUATERNION") meshopt_decodeFilterQuat(decoded.data(), count, stride);
  if (view.filter == "EXPONENTIAL") meshopt_decodeFilterExp(decoded.data(), count, stride);
  return "";
}

}  // namespace geri::gltf
