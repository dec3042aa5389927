// The one checked reader of glTF 2.0 accessors and mesh primitives, shared by both readers of
// glTF: mesh files (readMesh, geometry/src/io/read_gltf.cpp) and scene includes
// (scene/src/gltf_import.cpp), so that a primitive one of them reads the other reads too.
// tinygltf parses the JSON and loads the buffers but checks neither that accessors stay inside
// their buffer views and buffers nor that indices stay inside the vertex arrays: that is done
// here, before a byte is read. The caller has loaded the file with tinygltf; this header only
// names its model, so that tinygltf's heavy header stays in the .cpp files that read it.
#pragma once

#include "geri/core/vec.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tinygltf {
class Model;
}

namespace geri::gltf {

// How messages name the file's elements: in words, as the mesh reader always has ("accessor 2",
// "buffer view 1", "mesh 0 ('quad') primitive 1"), or as JSON paths, as the scene include always
// has ("accessors[2]", "bufferViews[1]", "meshes[0].primitives[1]").
enum class ElementNames { Words, JsonPaths };

// The extensions of glTF's vertex data this reader implements (KHR_draco_mesh_compression,
// EXT_meshopt_compression and its KHR_ name, KHR_mesh_quantization): what both readers accept
// in extensionsRequired, the include adding its material and light extensions to the list.
const std::vector<std::string>& geometryExtensions();

// A loaded file and where its messages go: every failure is an InputError at (path, element)
// whose problem ends with `suffix` (the include adds " (included from <scene> at <key>)").
// It also keeps what was decoded from compressed data (meshopt buffer views, Draco
// primitives), so that each is decoded once however often it is read.
class GltfSource {
 public:
  GltfSource(const tinygltf::Model& model, std::string path, ElementNames names, std::string suffix = "");

  const tinygltf::Model& model() const { return model_; }
  const std::string& path() const { return path_; }
  ElementNames names() const { return names_; }

  [[noreturn]] void fail(const std::string& element, const std::string& problem) const;
  // Throws "<what> <index> does not exist; expected an index below <size>" at `user`.
  void checkIndex(int index, size_t size, const std::string& user, const std::string& what) const;

  std::string accessorName(size_t index) const;
  std::string bufferViewName(size_t index) const;
  std::string bufferName(size_t index) const;
  std::string primitiveName(size_t mesh, size_t primitive) const;

  struct Decoded;  // gltf_primitive.cpp
  Decoded& decoded() const { return *decoded_; }

 private:
  const tinygltf::Model& model_;
  std::string path_;
  ElementNames names_;
  std::string suffix_;
  std::shared_ptr<Decoded> decoded_;
};

// Throws, at "extensionsRequired", for the first required extension not in `implemented`:
// "the file requires extension X, which geri does not implement; geri implements 'A', 'B'".
// Called before any accessor is read.
void checkRequiredExtensions(const GltfSource& source, const std::vector<std::string>& implemented);
// The extensions in extensionsUsed that are not in `implemented`, in file order.
std::vector<std::string> unimplementedExtensions(const tinygltf::Model& model,
                                                 const std::vector<std::string>& implemented);

// An accessor's elements, decoded and bounds-checked: count × components numbers, in double
// precision (normalized integers already mapped to [0, 1] or [−1, 1]).
struct AccessorValues {
  size_t count = 0;
  int components = 0;
  std::vector<double> values;
  double at(size_t element, int component) const { return values[element * size_t(components) + size_t(component)]; }
};

// Whether an integer accessor must be normalized (colours, texture coordinates), must not be
// (animation times), or may be either (indices, read as the integers they hold).
enum class IntegerNormalization { Required, Forbidden, Either };

// What a use of an accessor allows.
struct AccessorUse {
  std::string user;                  // the element that refers to it, e.g. meshes[0].primitives[1]
  std::string role;                  // e.g. POSITION, indices, input
  int type = 0;                      // TINYGLTF_TYPE_SCALAR, _VEC2, …
  std::vector<int> componentTypes;   // TINYGLTF_COMPONENT_TYPE_FLOAT, …
  IntegerNormalization integers = IntegerNormalization::Forbidden;
  std::string elementNoun = "element";  // what an element is called in messages ("vertex 2 holds …")
};

// Reads accessor `index` for `use`: its type and component type checked, every element checked
// to lie inside its buffer view and buffer (with the view's byteStride), sparse substitutions
// applied (on zeros when there is no bufferView), every value checked to be finite. A
// meshopt-compressed buffer view is read decoded; an accessor of a Draco primitive that
// readPrimitive has decoded is read from the Draco data.
AccessorValues readAccessor(const GltfSource& source, int index, const AccessorUse& use);

// A triangle primitive's data in its node's frame, as the file has it.
struct PrimitiveGeometry {
  std::vector<Vec3f> positions;
  bool hasNormals = false;
  std::vector<Vec3f> normals;  // one per position when hasNormals
  bool hasTexcoords = false;
  // TEXCOORD_n's (s, t) per vertex as decoded (n: readPrimitive's texcoordSet), t running down the image. Kept in double
  // precision: each reader flips t to geri's upward v in the arithmetic it always has.
  AccessorValues texcoords;
  // COLOR_0 per vertex (float, or normalized unsigned byte or short; VEC3 or VEC4), linear RGB
  // as the spec defines it (glTF 2.0, 3.7.2.1); an alpha component (VEC4) is dropped and
  // colorAlphaDropped says so, for the caller's warning.
  bool hasColors = false;
  bool colorAlphaDropped = false;
  std::vector<Vec3f> colors;
  // Three per triangle, counter-clockwise in the node's frame: strips and fans unrolled, a
  // trailing part-triangle left out.
  std::vector<uint32_t> corners;
};

// The primitive's mode, checked to be a glTF mode (0 to 6); TRIANGLES (4) when absent.
int primitiveMode(const GltfSource& source, size_t mesh, size_t primitive);
// TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN: the modes readPrimitive reads.
bool isTriangleMode(int mode);

// Reads mesh `mesh`'s primitive `primitive` (a triangle mode): POSITION (float VEC3, required),
// NORMAL (float VEC3) and TEXCOORD_<texcoordSet> (float, or normalized unsigned byte or short,
// VEC2), one element per vertex, and the indices (unsigned byte, short or int; none: the
// vertices in order), each below the vertex count. With KHR_mesh_quantization in extensionsUsed,
// POSITION, NORMAL and the TEXCOORD set may also be the integer types that extension allows. A
// primitive with KHR_draco_mesh_compression is decoded from its Draco stream first (its
// accessors give the layout, the stream the values).
PrimitiveGeometry readPrimitive(const GltfSource& source, size_t mesh, size_t primitive, int texcoordSet = 0);

}  // namespace geri::gltf
