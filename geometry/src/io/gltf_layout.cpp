#include "geri/geometry/gltf_layout.h"

#include <tiny_gltf.h>

#include <cstring>
#include <fstream>

namespace geri::gltf {

size_t componentBytes(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT: case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT: case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return 8;
  }
  return 0;
}

std::string componentTypeName(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT: return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return "DOUBLE";
  }
  return "component type " + std::to_string(componentType);
}

int componentsOf(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
  }
  return 0;
}

std::string typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
  }
  return "type " + std::to_string(type);
}

namespace {

uint32_t littleEndian32(const unsigned char* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

}  // namespace

std::string containerProblem(const std::string& path, bool binary) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";  // the reader reports files it cannot open
  const auto fileSize = static_cast<unsigned long long>(in.tellg());
  in.seekg(0);
  unsigned char header[20] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  const auto got = size_t(in.gcount());
  if (!binary) {
    // A byte-order mark, or a NUL among the first bytes (JSON starts with ASCII): UTF-16/32.
    const bool bom16 = got >= 2 && ((header[0] == 0xFF && header[1] == 0xFE) || (header[0] == 0xFE && header[1] == 0xFF));
    bool nul = false;
    for (size_t i = 0; i < got; ++i) nul |= header[i] == 0;
    if (bom16 || nul)
      return "the file is UTF-16 or UTF-32 text (or binary data); expected glTF JSON in UTF-8";
    return "";
  }
  if (fileSize < 12)
    return "the file has " + std::to_string(fileSize) + " bytes, fewer than the 12-byte GLB header; expected a binary glTF";
  if (std::memcmp(header, "glTF", 4) != 0) return "the file does not start with 'glTF'; expected a binary glTF (.glb)";
  const uint32_t version = littleEndian32(header + 4), length = littleEndian32(header + 8);
  if (version != 2) return "GLB container version " + std::to_string(version) + "; expected 2";
  if (length > fileSize)
    return "the GLB header declares " + std::to_string(length) + " bytes but the file has " + std::to_string(fileSize) +
           "; the file is truncated";
  if (length < 20) return "the GLB header declares " + std::to_string(length) + " bytes, too few for a JSON chunk";
  if (got < 20) return "the file ends inside the first chunk header; expected a JSON chunk at byte 12";
  // Chunk headers: 4 bytes length, 4 bytes type; the JSON chunk comes first (glTF 2.0, 4.4.3).
  unsigned long long offset = 12;
  for (int chunk = 0; offset < length; ++chunk) {
    unsigned char chunkHeader[8];
    if (length - offset < 8)
      return "chunk " + std::to_string(chunk) + " at byte " + std::to_string(offset) +
             " has no room for its 8-byte header within the declared " + std::to_string(length) + " bytes";
    in.seekg(std::streamoff(offset));
    in.read(reinterpret_cast<char*>(chunkHeader), 8);
    if (in.gcount() != 8) return "the file ends inside the header of chunk " + std::to_string(chunk);
    const uint32_t chunkLength = littleEndian32(chunkHeader), type = littleEndian32(chunkHeader + 4);
    if (chunk == 0 && type != 0x4E4F534Au) return "the first chunk is not JSON; expected the JSON chunk first";
    if (chunkLength > length - offset - 8)
      return std::string(chunk == 0 ? "JSON" : type == 0x004E4942u ? "BIN" : "chunk " + std::to_string(chunk)) +
             " chunk at byte " + std::to_string(offset) + " claims " + std::to_string(chunkLength) +
             " bytes, past the end of the " + std::to_string(length) + "-byte file; the file is truncated or corrupt";
    offset += 8ull + chunkLength;
  }
  return "";
}

}  // namespace geri::gltf
