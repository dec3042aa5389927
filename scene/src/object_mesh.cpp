#include "object_mesh.h"

#include "geri/geometry/mesh_ops.h"

#include <utility>

namespace geri::detail {

namespace {

TriangleMesh toWorldTriangles(const PolygonMesh& mesh, const Transform& worldFromObject) {
  TriangleMesh t = toTriangleMesh(mesh);
  for (Vec3f& p : t.positions) p = worldFromObject.applyToPoint(p);
  // A mirroring transform turns faces inside out; flip winding so geometric normals stay outward.
  if (worldFromObject.determinant3x3() < 0)
    for (size_t k = 0; k + 2 < t.triangles.size(); k += 3) std::swap(t.triangles[k + 1], t.triangles[k + 2]);
  for (Vec3f& n : t.normals) {
    const Vec3f w = worldFromObject.applyToNormal(n);
    const float l = length(w);
    n = l > 0 ? w / l : Vec3f(0, 0, 1);
  }
  // Vector attributes (principal directions, the affine normal) turn with the object; scalars
  // stay in the object's own units.
  for (VertexAttribute& a : t.vertexAttributes) {
    if (a.components != 3) continue;
    for (size_t k = 0; k + 2 < a.values.size(); k += 3) {
      const Vec3f w = worldFromObject.applyToVector(Vec3f(a.values[k], a.values[k + 1], a.values[k + 2]));
      a.values[k] = w.x, a.values[k + 1] = w.y, a.values[k + 2] = w.z;
    }
  }
  return t;
}

}  // namespace

void setObjectMesh(Object& object, const PolygonMesh& mesh) {
  object.mesh = toWorldTriangles(mesh, object.moves() ? Transform() : object.worldFromObject);
}

}  // namespace geri::detail
