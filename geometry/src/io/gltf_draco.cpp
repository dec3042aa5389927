#include "gltf_draco.h"

#include <draco/compression/decode.h>
#include <tiny_gltf.h>  // the TINYGLTF_COMPONENT_TYPE_* values

#include <cstring>

namespace geri::gltf {

namespace {

// The attribute's values at every point, converted to T, tightly packed.
template <class T>
bool convertAttribute(const draco::PointAttribute& attribute, size_t points, int components,
                      std::vector<unsigned char>& out) {
  out.resize(points * size_t(components) * sizeof(T));
  std::vector<T> element(static_cast<size_t>(components));
  for (size_t p = 0; p < points; ++p) {
    const draco::AttributeValueIndex value = attribute.mapped_index(draco::PointIndex(uint32_t(p)));
    if (value.value() >= attribute.size()) return false;
    if (!attribute.ConvertValue<T>(value, int8_t(components), element.data())) return false;
    std::memcpy(out.data() + p * element.size() * sizeof(T), element.data(), element.size() * sizeof(T));
  }
  return true;
}

bool convertAttribute(const draco::PointAttribute& attribute, size_t points, const DracoAttributeRequest& request,
                      std::vector<unsigned char>& out) {
  switch (request.componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return convertAttribute<int8_t>(attribute, points, request.components, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return convertAttribute<uint8_t>(attribute, points, request.components, out);
    case TINYGLTF_COMPONENT_TYPE_SHORT: return convertAttribute<int16_t>(attribute, points, request.components, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return convertAttribute<uint16_t>(attribute, points, request.components, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return convertAttribute<uint32_t>(attribute, points, request.components, out);
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return convertAttribute<float>(attribute, points, request.components, out);
  }
  return false;
}

}  // namespace

std::string decodeDraco(const unsigned char* bytes, size_t size, const std::vector<DracoAttributeRequest>& requests,
                        DracoPrimitive& result) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes), size);
  const auto geometryType = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!geometryType.ok()) return "Draco cannot read the stream: " + geometryType.status().error_msg_string();
  if (geometryType.value() != draco::TRIANGULAR_MESH)
    return "the Draco stream holds a point cloud; expected a triangle mesh";
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) return "Draco cannot decode the stream: " + decoded.status().error_msg_string();
  const draco::Mesh& mesh = *decoded.value();

  result.pointCount = mesh.num_points();
  result.corners.clear();
  result.corners.reserve(size_t(mesh.num_faces()) * 3);
  for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh.face(f);
    for (int c = 0; c < 3; ++c) {
      if (face[c].value() >= result.pointCount)
        return "Draco face " + std::to_string(f.value()) + " names point " + std::to_string(face[c].value()) +
               " of " + std::to_string(result.pointCount);
      result.corners.push_back(face[c].value());
    }
  }
  result.attributes.assign(requests.size(), {});
  for (size_t r = 0; r < requests.size(); ++r) {
    const DracoAttributeRequest& request = requests[r];
    const draco::PointAttribute* attribute = mesh.GetAttributeByUniqueId(request.uniqueId);
    if (!attribute) return "the Draco stream has no attribute with id " + std::to_string(request.uniqueId);
    if (int(attribute->num_components()) != request.components)
      return "Draco attribute " + std::to_string(request.uniqueId) + " has " +
             std::to_string(int(attribute->num_components())) + " components; the accessor expects " +
             std::to_string(request.components);
    if (!convertAttribute(*attribute, result.pointCount, request, result.attributes[r]))
      return "Draco attribute " + std::to_string(request.uniqueId) + " cannot be read as the accessor's component type";
  }
  return "";
}

}  // namespace geri::gltf
