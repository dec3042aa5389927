// The indexed polygon mesh every reader produces and every geometry stage consumes, and the
// triangle mesh the renderer is handed at the end of the pipeline.
#pragma once

#include "geri/core/vec.h"

#include <cstdint>
#include <string>
#include <vector>

namespace geri {

// A per-vertex or per-face-corner attribute (normals, UVs). With `indices` empty the values are
// per vertex (values.size() == positions.size()); otherwise there is one index per face corner
// (indices.size() == PolygonMesh::faceIndices.size()) into `values`, as OBJ stores them.
template <class T>
struct CornerAttribute {
  std::vector<T> values;
  std::vector<uint32_t> indices;

  bool empty() const { return values.empty(); }
  bool perCorner() const { return !indices.empty(); }
  void clear() { values.clear(); indices.clear(); }
};

// A material a mesh file brings with it (OBJ's MTL, glTF's materials), in Phong terms.
struct MeshMaterial {
  std::string name;
  Vec3f ka{0.0f};
  Vec3f kd{0.8f};
  Vec3f ks{0.0f};
  float shininess = 32.0f;
  Vec3f emission{0.0f};
};

// A named per-vertex field (curvature and the like): `components` floats per vertex (1 for a
// scalar, 3 for a vector), so values.size() == components × positions.size(). Operations that
// move or merge vertices (subdivide, simplify) drop them; compute them last.
struct VertexAttribute {
  std::string name;
  int components = 1;
  std::vector<float> values;
};

struct PolygonMesh {
  std::vector<Vec3f> positions;
  std::vector<uint32_t> faceSizes;    // number of corners of each face
  std::vector<uint32_t> faceIndices;  // the faces' vertex indices, concatenated
  CornerAttribute<Vec3f> normals;
  CornerAttribute<Vec2f> uvs;
  // Vertex colours, linear RGB, multiplying the material's kd and ka. Readers convert to linear
  // where the format's convention is sRGB: glTF's COLOR_0 is linear by its spec (read as is);
  // PLY red/green/blue and OBJ `v x y z r g b` are display colours by convention, so 8-bit and
  // float values alike are taken as sRGB and decoded (writers encode them back the same way).
  // An alpha channel (glTF VEC4, PLY alpha) is dropped with a warning.
  CornerAttribute<Vec3f> colors;
  std::vector<int32_t> faceMaterials;  // empty, or one per face: index into `materials`, -1 for none
  std::vector<MeshMaterial> materials;
  std::vector<VertexAttribute> vertexAttributes;

  size_t faceCount() const { return faceSizes.size(); }
  size_t cornerCount() const { return faceIndices.size(); }
};

// Triangles with per-vertex attributes only, as the renderer's acceleration structure wants them.
struct TriangleMesh {
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;  // empty or one per vertex, unit length
  std::vector<Vec2f> uvs;      // empty or one per vertex
  std::vector<Vec3f> colors;   // empty or one per vertex, linear RGB (PolygonMesh::colors)
  std::vector<uint32_t> triangles;        // 3 indices per triangle
  std::vector<int32_t> triangleMaterials;  // empty or one per triangle (index into the mesh's materials, -1 none)
  std::vector<VertexAttribute> vertexAttributes;  // per (split) vertex, as in PolygonMesh

  size_t triangleCount() const { return triangles.size() / 3; }
};

}  // namespace geri
