#include "geri/geometry/gltf_layout.h"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>
#include <vector>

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

constexpr const char* kConvert = ", which geri does not read; convert it to glTF 2.0 (e.g. re-export it with a current exporter)";

// Reads asset.version from glTF JSON without building the document (a file may embed megabytes
// of base64), stopping once it is found; also notes whether a top-level array of glTF 2.0
// (meshes, accessors, buffers, bufferViews, nodes) is an object keyed by id, as in glTF 1.0.
class AssetVersionScan : public nlohmann::json_sax<nlohmann::json> {
 public:
  bool found = false;
  std::string version;
  bool idKeyedArrays = false;

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool string(string_t& value) override {
    if (depth_ == 2 && keys_.size() == 2 && keys_[0] == "asset" && keys_[1] == "version") {
      found = true;
      version = value;
      return false;  // nothing else is needed
    }
    return true;
  }
  bool start_object(std::size_t) override {
    if (keys_.size() == 1 && depth_ == 1)
      for (const char* name : {"meshes", "accessors", "buffers", "bufferViews", "nodes"})
        idKeyedArrays |= keys_[0] == name;
    open(true);
    return true;
  }
  bool start_array(std::size_t) override {
    open(false);
    return true;
  }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& name) override {
    if (depth_ <= 2 && isObject_.back()) {
      keys_.resize(depth_ - 1);
      keys_.push_back(name);
    }
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  void open(bool object) {
    ++depth_;
    isObject_.push_back(object);
  }
  bool close() {
    --depth_;
    isObject_.pop_back();
    if (keys_.size() > depth_) keys_.resize(depth_);
    return true;
  }
  size_t depth_ = 0;              // containers open
  std::vector<std::string> keys_;  // the key at each depth, kept for the first two
  std::vector<bool> isObject_{false};
};

// glTF 1.0 named, or "" for JSON that is glTF 2.0, or that is not valid JSON (tinygltf reports it).
std::string versionProblem(const std::string& text) {
  AssetVersionScan scan;
  bool complete = false;
  try {
    complete = nlohmann::json::sax_parse(text, &scan);
  } catch (const std::exception&) {
    return "";
  }
  if (scan.found) {
    if (scan.version.rfind("1.", 0) == 0 || scan.version == "1")
      return "the file is glTF " + scan.version + kConvert;
    return "";
  }
  if (!complete) return "";  // not JSON: tinygltf's message says where
  return std::string(scan.idKeyedArrays ? "the file has no asset version and looks like glTF 1.0 (its arrays are "
                                          "objects keyed by id)"
                                        : "the file has no asset version, which glTF 2.0 requires, so it is glTF 1.0 "
                                          "or not glTF") +
         kConvert;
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
    in.seekg(0);
    return versionProblem(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()));
  }
  if (fileSize < 12)
    return "the file has " + std::to_string(fileSize) + " bytes, fewer than the 12-byte GLB header; expected a binary glTF";
  if (std::memcmp(header, "glTF", 4) != 0) return "the file does not start with 'glTF'; expected a binary glTF (.glb)";
  const uint32_t version = littleEndian32(header + 4), length = littleEndian32(header + 8);
  // Binary glTF 1.0 (KHR_binary_glTF) has container version 1 and a different chunk layout.
  if (version == 1) return std::string("the file is binary glTF 1.0 (GLB container version 1)") + kConvert;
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
    if (chunk == 0) {
      std::string json(chunkLength, '\0');
      in.read(json.data(), std::streamsize(chunkLength));
      if (const std::string problem = versionProblem(json); !problem.empty()) return problem;
    }
    offset += 8ull + chunkLength;
  }
  return "";
}

namespace {

// What tinygltf refuses in a valid file, changed in the JSON before it parses and changed back
// in the model after: meshopt fallback buffers without data (given a one-byte data: URI, then
// emptied), and the indices accessors of Draco primitives, which have no bufferView (given the
// Draco stream's, then none again).
struct LoaderDetours {
  std::vector<size_t> emptiedBuffers;
  std::vector<size_t> detachedAccessors;
  bool empty() const { return emptiedBuffers.empty() && detachedAccessors.empty(); }
};

void detachDracoIndices(nlohmann::json& document, LoaderDetours& detours) {
  if (!document.contains("meshes") || !document["meshes"].is_array() || !document.contains("accessors") ||
      !document["accessors"].is_array())
    return;
  auto& accessors = document["accessors"];
  for (auto& mesh : document["meshes"]) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (auto& primitive : mesh["primitives"]) {
      if (!primitive.is_object() || !primitive.contains("extensions") || !primitive["extensions"].is_object()) continue;
      const auto draco = primitive["extensions"].find("KHR_draco_mesh_compression");
      if (draco == primitive["extensions"].end() || !draco->is_object() || !draco->contains("bufferView") ||
          !(*draco)["bufferView"].is_number_unsigned() || !primitive.contains("indices") ||
          !primitive["indices"].is_number_unsigned())
        continue;
      const size_t indices = primitive["indices"].get<size_t>();
      if (indices >= accessors.size() || !accessors[indices].is_object() || accessors[indices].contains("bufferView"))
        continue;
      accessors[indices]["bufferView"] = (*draco)["bufferView"];
      detours.detachedAccessors.push_back(indices);
    }
  }
}

void stubFallbackBuffers(nlohmann::json& document, LoaderDetours& detours) {
  if (!document.contains("buffers") || !document["buffers"].is_array()) return;
  auto& buffers = document["buffers"];
  for (size_t b = 0; b < buffers.size(); ++b) {
    auto& buffer = buffers[b];
    if (!buffer.is_object() || buffer.contains("uri") || !buffer.contains("extensions") ||
        !buffer["extensions"].is_object())
      continue;
    bool fallback = false;
    for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"}) {
      const auto it = buffer["extensions"].find(name);
      fallback |= it != buffer["extensions"].end() && it->is_object() && it->value("fallback", false) == true;
    }
    if (!fallback) continue;
    buffer["uri"] = "data:application/octet-stream;base64,AA==";
    buffer["byteLength"] = 1;
    detours.emptiedBuffers.push_back(b);
  }
}

}  // namespace

bool loadModel(tinygltf::TinyGLTF& loader, tinygltf::Model& model, std::string& errors, std::string& warnings,
               const std::string& path, bool binary) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes = in ? std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()) : "";
  // The JSON text: the whole file, or a GLB's first chunk (containerProblem has checked the header).
  size_t jsonBegin = 0, jsonLength = bytes.size();
  if (binary && bytes.size() >= 20) {
    jsonBegin = 20;
    jsonLength = std::min<size_t>(littleEndian32(reinterpret_cast<const unsigned char*>(bytes.data()) + 12),
                                  bytes.size() - 20);
  }
  // Only a file that names a fallback or Draco needs a detour; every other file loads as it
  // always has.
  const std::string_view text = std::string_view(bytes).substr(jsonBegin, jsonLength);
  const bool mayNeedDetour = text.find("\"fallback\"") != std::string_view::npos ||
                             text.find("\"KHR_draco_mesh_compression\"") != std::string_view::npos;
  LoaderDetours detours;
  nlohmann::json document;
  if (mayNeedDetour) {
    document = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
    if (!document.is_discarded() && document.is_object()) {
      stubFallbackBuffers(document, detours);
      detachDracoIndices(document, detours);
    }
  }
  if (detours.empty())
    return binary ? loader.LoadBinaryFromFile(&model, &errors, &warnings, path)
                  : loader.LoadASCIIFromFile(&model, &errors, &warnings, path);

  const size_t slash = path.find_last_of("/\\");
  const std::string baseDirectory = slash == std::string::npos ? "" : path.substr(0, slash);
  std::string json = document.dump();
  bool ok = false;
  if (!binary) {
    ok = loader.LoadASCIIFromString(&model, &errors, &warnings, json.data(), unsigned(json.size()), baseDirectory);
  } else {
    // The GLB again, its JSON chunk replaced (padded with spaces to 4 bytes, glTF 2.0 4.4.3.1).
    json.append((4 - json.size() % 4) % 4, ' ');
    const size_t rest = jsonBegin + jsonLength;
    std::string glb(bytes, 0, 12);
    const auto put32 = [](std::string& s, size_t at, uint32_t v) {
      for (int i = 0; i < 4; ++i) s[at + size_t(i)] = char((v >> (8 * i)) & 0xFF);
    };
    glb.append(8, '\0');
    put32(glb, 12, uint32_t(json.size()));
    glb.replace(16, 4, "JSON");
    glb += json;
    glb.append(bytes, rest, std::string::npos);
    put32(glb, 8, uint32_t(glb.size()));
    ok = loader.LoadBinaryFromMemory(&model, &errors, &warnings, reinterpret_cast<const unsigned char*>(glb.data()),
                                     unsigned(glb.size()), baseDirectory);
  }
  for (size_t b : detours.emptiedBuffers)
    if (b < model.buffers.size()) model.buffers[b].data.clear();
  for (size_t a : detours.detachedAccessors)
    if (a < model.accessors.size()) model.accessors[a].bufferView = -1;
  return ok;
}

}  // namespace geri::gltf
