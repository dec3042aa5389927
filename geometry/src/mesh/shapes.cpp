#include "geri/geometry/shapes.h"

namespace geri {

PolygonMesh makePlane(float size) {
  const float h = 0.5f * size;
  PolygonMesh mesh;
  // Counter-clockwise seen from +Y, so the geometric normal is +Y.
  mesh.positions = {{-h, 0, -h}, {-h, 0, h}, {h, 0, h}, {h, 0, -h}};
  mesh.faceSizes = {4};
  mesh.faceIndices = {0, 1, 2, 3};
  mesh.normals.values = {{0, 1, 0}, {0, 1, 0}, {0, 1, 0}, {0, 1, 0}};
  mesh.uvs.values = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  return mesh;
}

PolygonMesh makeBox(const Vec3f& size) {
  const Vec3f h = 0.5f * size;
  PolygonMesh mesh;
  for (int i = 0; i < 8; ++i)
    mesh.positions.push_back({(i & 1) ? h.x : -h.x, (i & 2) ? h.y : -h.y, (i & 4) ? h.z : -h.z});
  // Each face counter-clockwise seen from outside.
  const uint32_t faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  const Vec3f faceNormals[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  mesh.uvs.values = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (uint32_t f = 0; f < 6; ++f) {
    mesh.faceSizes.push_back(4);
    mesh.normals.values.push_back(faceNormals[f]);
    for (uint32_t k = 0; k < 4; ++k) {
      mesh.faceIndices.push_back(faces[f][k]);
      mesh.normals.indices.push_back(f);
      mesh.uvs.indices.push_back(k);
    }
  }
  return mesh;
}

}  // namespace geri
