#include "geri/geometry/mesh_ops.h"

#include "geri/core/error.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

namespace geri {

namespace {

std::string faceName(size_t f) { return "face " + std::to_string(f); }

template <class T>
bool attributeFinite(const T& v);
template <>
bool attributeFinite(const Vec3f& v) { return isFinite(v); }
template <>
bool attributeFinite(const Vec2f& v) { return std::isfinite(v.x) && std::isfinite(v.y); }

template <class T>
void checkAttribute(const CornerAttribute<T>& attribute, const PolygonMesh& mesh, const std::string& file,
                    const char* name) {
  if (attribute.empty()) return;
  if (!attribute.perCorner()) {
    if (attribute.values.size() != mesh.positions.size())
      throw InputError({file, 0, 0, name},
                       std::to_string(attribute.values.size()) + " per-vertex values for " +
                           std::to_string(mesh.positions.size()) + " vertices; expected one per vertex");
  } else {
    if (attribute.indices.size() != mesh.faceIndices.size())
      throw InputError({file, 0, 0, name}, std::to_string(attribute.indices.size()) + " corner indices for " +
                                               std::to_string(mesh.faceIndices.size()) +
                                               " face corners; expected one per corner");
    size_t corner = 0;
    for (size_t f = 0; f < mesh.faceSizes.size(); ++f)
      for (uint32_t k = 0; k < mesh.faceSizes[f]; ++k, ++corner)
        if (attribute.indices[corner] >= attribute.values.size())
          throw InputError({file, 0, 0, faceName(f)},
                           std::string(name) + " index " + std::to_string(attribute.indices[corner]) +
                               " is out of range; expected below " + std::to_string(attribute.values.size()));
  }
  for (size_t i = 0; i < attribute.values.size(); ++i)
    if (!attributeFinite(attribute.values[i]))
      throw InputError({file, 0, 0, std::string(name) + " " + std::to_string(i)},
                       "value is NaN or infinite; expected finite numbers");
}

// Twice the vector area of a polygon (Newell's method): robust for non-planar and concave faces.
Vec3f polygonAreaVector(const std::vector<Vec3f>& p, const uint32_t* idx, uint32_t n) {
  Vec3f sum(0.0f);
  for (uint32_t i = 0; i < n; ++i) sum += cross(p[idx[i]], p[idx[(i + 1) % n]]);
  return sum;
}

}  // namespace

void requireModerateVertexDegree(const PolygonMesh& mesh, const char* op, const std::string& source) {
  std::vector<uint32_t> faces(mesh.positions.size(), 0);
  for (uint32_t v : mesh.faceIndices) {
    if (v >= faces.size() || ++faces[v] <= kMaxOpVertexFaces) continue;
    size_t total = 0;
    for (uint32_t w : mesh.faceIndices) total += w == v;
    throw InputError({source, 0, 0, "vertex " + std::to_string(v)},
                     std::string(op) + ": the vertex is used by " + std::to_string(total) +
                         " faces; expected at most " + std::to_string(kMaxOpVertexFaces) +
                         " (the work around a vertex grows with the square of its faces)");
  }
}

void checkMeshIndices(const PolygonMesh& mesh, const std::string& file) {
  size_t corners = 0;
  for (size_t f = 0; f < mesh.faceSizes.size(); ++f) {
    if (mesh.faceSizes[f] == 0)
      throw InputError({file, 0, 0, faceName(f)}, "face has no vertices; expected at least three");
    corners += mesh.faceSizes[f];
  }
  if (corners != mesh.faceIndices.size())
    throw InputError({file, 0, 0, ""}, "face sizes add up to " + std::to_string(corners) + " corners but " +
                                           std::to_string(mesh.faceIndices.size()) + " indices are given");
  size_t corner = 0;
  for (size_t f = 0; f < mesh.faceSizes.size(); ++f)
    for (uint32_t k = 0; k < mesh.faceSizes[f]; ++k, ++corner)
      if (mesh.faceIndices[corner] >= mesh.positions.size())
        throw InputError({file, 0, 0, faceName(f)},
                         "vertex index " + std::to_string(mesh.faceIndices[corner]) +
                             " is out of range; the mesh has " + std::to_string(mesh.positions.size()) +
                             " vertices");
  for (size_t v = 0; v < mesh.positions.size(); ++v)
    if (!isFinite(mesh.positions[v]))
      throw InputError({file, 0, 0, "vertex " + std::to_string(v)},
                       "coordinate is NaN or infinite; expected finite numbers");
  checkAttribute(mesh.normals, mesh, file, "normal");
  checkAttribute(mesh.uvs, mesh, file, "uv");
  checkAttribute(mesh.colors, mesh, file, "colour");
  if (!mesh.faceMaterials.empty()) {
    if (mesh.faceMaterials.size() != mesh.faceSizes.size())
      throw InputError({file, 0, 0, "materials"}, "face material count differs from the face count");
    for (size_t f = 0; f < mesh.faceMaterials.size(); ++f)
      if (mesh.faceMaterials[f] < -1 || mesh.faceMaterials[f] >= int32_t(mesh.materials.size()))
        throw InputError({file, 0, 0, faceName(f)}, "material index " + std::to_string(mesh.faceMaterials[f]) +
                                                        " is out of range");
  }
}

size_t removeDegenerateFaces(PolygonMesh& mesh) {
  // A face is degenerate if it has fewer than three distinct vertices or its area vanishes
  // relative to its size (a sliver whose normal is pure rounding noise).
  std::vector<char> keep(mesh.faceSizes.size(), 1);
  size_t dropped = 0, corner = 0;
  std::vector<uint32_t> distinct;
  for (size_t f = 0; f < mesh.faceSizes.size(); ++f) {
    const uint32_t n = mesh.faceSizes[f];
    const uint32_t* idx = mesh.faceIndices.data() + corner;
    corner += n;
    distinct.assign(idx, idx + n);
    std::sort(distinct.begin(), distinct.end());
    const size_t distinctCount = size_t(std::unique(distinct.begin(), distinct.end()) - distinct.begin());
    bool degenerate = distinctCount < 3;
    if (!degenerate) {
      float longest2 = 0;
      for (uint32_t i = 0; i < n; ++i) {
        const Vec3f e = mesh.positions[idx[(i + 1) % n]] - mesh.positions[idx[i]];
        longest2 = std::max(longest2, dot(e, e));
      }
      const float area2 = length(polygonAreaVector(mesh.positions, idx, n));
      degenerate = !(area2 > 1e-12f * longest2);  // also catches NaN
    }
    if (degenerate) {
      keep[f] = 0;
      ++dropped;
    }
  }
  if (dropped == 0) return 0;

  PolygonMesh out;
  out.positions = std::move(mesh.positions);
  out.materials = std::move(mesh.materials);
  out.normals.values = std::move(mesh.normals.values);
  out.uvs.values = std::move(mesh.uvs.values);
  out.colors.values = std::move(mesh.colors.values);
  corner = 0;
  for (size_t f = 0; f < mesh.faceSizes.size(); ++f) {
    const uint32_t n = mesh.faceSizes[f];
    if (keep[f]) {
      out.faceSizes.push_back(n);
      out.faceIndices.insert(out.faceIndices.end(), mesh.faceIndices.begin() + corner,
                             mesh.faceIndices.begin() + corner + n);
      if (mesh.normals.perCorner())
        out.normals.indices.insert(out.normals.indices.end(), mesh.normals.indices.begin() + corner,
                                   mesh.normals.indices.begin() + corner + n);
      if (mesh.uvs.perCorner())
        out.uvs.indices.insert(out.uvs.indices.end(), mesh.uvs.indices.begin() + corner,
                               mesh.uvs.indices.begin() + corner + n);
      if (mesh.colors.perCorner())
        out.colors.indices.insert(out.colors.indices.end(), mesh.colors.indices.begin() + corner,
                                  mesh.colors.indices.begin() + corner + n);
      if (!mesh.faceMaterials.empty()) out.faceMaterials.push_back(mesh.faceMaterials[f]);
    }
    corner += n;
  }
  mesh = std::move(out);
  return dropped;
}

void computeVertexNormals(PolygonMesh& mesh) {
  std::vector<Vec3f> sums(mesh.positions.size(), Vec3f(0.0f));
  size_t corner = 0;
  for (size_t f = 0; f < mesh.faceSizes.size(); ++f) {
    const uint32_t n = mesh.faceSizes[f];
    const uint32_t* idx = mesh.faceIndices.data() + corner;
    corner += n;
    const Vec3f area = polygonAreaVector(mesh.positions, idx, n);
    const float areaLength = length(area);
    if (!(areaLength > 0)) continue;
    const Vec3f faceNormal = area / areaLength;
    for (uint32_t i = 0; i < n; ++i) {
      const Vec3f& p = mesh.positions[idx[i]];
      const Vec3f a = mesh.positions[idx[(i + n - 1) % n]] - p;
      const Vec3f b = mesh.positions[idx[(i + 1) % n]] - p;
      const float la = length(a), lb = length(b);
      if (!(la > 0 && lb > 0)) continue;
      const float angle = std::acos(std::clamp(dot(a, b) / (la * lb), -1.0f, 1.0f));
      sums[idx[i]] += angle * faceNormal;
    }
  }
  for (Vec3f& s : sums) {
    const float l = length(s);
    s = l > 0 ? s / l : Vec3f(0, 0, 1);  // isolated vertex: any unit vector, it is never shaded
  }
  mesh.normals.values = std::move(sums);
  mesh.normals.indices.clear();
}

namespace {

// Ear clipping of a simple polygon projected onto the plane of its area vector
// (Meisters 1975, "Polygons have ears"). Falls back to a fan if no ear is found,
// which only happens for self-intersecting input.
void triangulatePolygon(const std::vector<Vec3f>& positions, const uint32_t* idx, uint32_t n,
                        std::vector<uint32_t>& localTriangles) {
  if (n == 3) {
    localTriangles.insert(localTriangles.end(), {0, 1, 2});
    return;
  }
  if (n == 4) {
    // Split along the shorter diagonal unless that leaves a fold (concave quad).
    const Vec3f& p0 = positions[idx[0]];
    const Vec3f& p1 = positions[idx[1]];
    const Vec3f& p2 = positions[idx[2]];
    const Vec3f& p3 = positions[idx[3]];
    const Vec3f normal = polygonAreaVector(positions, idx, 4);
    const bool diagonal02Valid = dot(cross(p1 - p0, p2 - p0), normal) > 0 && dot(cross(p2 - p0, p3 - p0), normal) > 0;
    const bool diagonal13Valid = dot(cross(p2 - p1, p3 - p1), normal) > 0 && dot(cross(p3 - p1, p0 - p1), normal) > 0;
    const Vec3f d02 = p2 - p0, d13 = p3 - p1;
    const bool use02 = diagonal02Valid && (!diagonal13Valid || dot(d02, d02) <= dot(d13, d13));
    if (use02)
      localTriangles.insert(localTriangles.end(), {0, 1, 2, 0, 2, 3});
    else
      localTriangles.insert(localTriangles.end(), {1, 2, 3, 1, 3, 0});
    return;
  }
  const Vec3f normal = polygonAreaVector(positions, idx, n);
  // Project onto the two axes orthogonal to the dominant normal component.
  int drop = 2;
  if (std::fabs(normal.x) >= std::fabs(normal.y) && std::fabs(normal.x) >= std::fabs(normal.z)) drop = 0;
  else if (std::fabs(normal.y) >= std::fabs(normal.z)) drop = 1;
  const int u = (drop + 1) % 3, v = (drop + 2) % 3;
  const float orientation = normal[drop] >= 0 ? 1.0f : -1.0f;
  std::vector<Vec2f> q(n);
  for (uint32_t i = 0; i < n; ++i) q[i] = Vec2f(positions[idx[i]][u], positions[idx[i]][v]);
  auto cross2 = [&](uint32_t a, uint32_t b, uint32_t c) {
    return orientation * ((q[b].x - q[a].x) * (q[c].y - q[a].y) - (q[b].y - q[a].y) * (q[c].x - q[a].x));
  };
  std::vector<uint32_t> ring(n);
  for (uint32_t i = 0; i < n; ++i) ring[i] = i;
  size_t guard = 0;
  while (ring.size() > 3 && guard < size_t(n) * n) {
    bool clipped = false;
    const size_t m = ring.size();
    for (size_t i = 0; i < m; ++i) {
      const uint32_t a = ring[(i + m - 1) % m], b = ring[i], c = ring[(i + 1) % m];
      if (cross2(a, b, c) <= 0) continue;  // reflex corner
      bool containsOther = false;
      for (size_t j = 0; j < m && !containsOther; ++j) {
        const uint32_t p = ring[j];
        if (p == a || p == b || p == c) continue;
        containsOther = cross2(a, b, p) >= 0 && cross2(b, c, p) >= 0 && cross2(c, a, p) >= 0;
      }
      if (containsOther) continue;
      localTriangles.insert(localTriangles.end(), {a, b, c});
      ring.erase(ring.begin() + long(i));
      clipped = true;
      break;
    }
    if (!clipped) break;
    ++guard;
  }
  for (size_t i = 1; i + 1 < ring.size(); ++i) localTriangles.insert(localTriangles.end(), {ring[0], ring[i], ring[i + 1]});
}

struct CornerKey {
  uint32_t position, normal, uv, color;
  bool operator==(const CornerKey& o) const {
    return position == o.position && normal == o.normal && uv == o.uv && color == o.color;
  }
};
struct CornerKeyHash {
  size_t operator()(const CornerKey& k) const {
    uint64_t h = k.position * 0x9E3779B97F4A7C15ull;
    h ^= (uint64_t(k.normal) + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2));
    h ^= (uint64_t(k.uv) + 0x85EBCA77C2B2AE63ull + (h << 6) + (h >> 2));
    h ^= (uint64_t(k.color) + 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2));
    return size_t(h);
  }
};

}  // namespace

TriangleMesh toTriangleMesh(const PolygonMesh& mesh) {
  TriangleMesh out;
  const bool splitCorners = mesh.normals.perCorner() || mesh.uvs.perCorner() || mesh.colors.perCorner();
  const bool hasNormals = !mesh.normals.empty();
  const bool hasUVs = !mesh.uvs.empty();
  const bool hasColors = !mesh.colors.empty();

  // Map each face corner to an output vertex.
  std::vector<uint32_t> cornerVertex(mesh.faceIndices.size());
  std::vector<uint32_t> sourceVertex;  // split: the mesh vertex of each output vertex
  if (!splitCorners) {
    out.positions = mesh.positions;
    if (hasNormals) out.normals = mesh.normals.values;
    if (hasUVs) out.uvs = mesh.uvs.values;
    if (hasColors) out.colors = mesh.colors.values;
    cornerVertex = mesh.faceIndices;
  } else {
    std::unordered_map<CornerKey, uint32_t, CornerKeyHash> vertexOf;
    vertexOf.reserve(mesh.faceIndices.size());
    for (size_t c = 0; c < mesh.faceIndices.size(); ++c) {
      const uint32_t p = mesh.faceIndices[c];
      const uint32_t n = !hasNormals ? 0 : (mesh.normals.perCorner() ? mesh.normals.indices[c] : p);
      const uint32_t t = !hasUVs ? 0 : (mesh.uvs.perCorner() ? mesh.uvs.indices[c] : p);
      const uint32_t k = !hasColors ? 0 : (mesh.colors.perCorner() ? mesh.colors.indices[c] : p);
      auto [it, inserted] = vertexOf.try_emplace(CornerKey{p, n, t, k}, uint32_t(out.positions.size()));
      if (inserted) {
        out.positions.push_back(mesh.positions[p]);
        sourceVertex.push_back(p);
        if (hasNormals) out.normals.push_back(mesh.normals.values[n]);
        if (hasUVs) out.uvs.push_back(mesh.uvs.values[t]);
        if (hasColors) out.colors.push_back(mesh.colors.values[k]);
      }
      cornerVertex[c] = it->second;
    }
  }
  for (Vec3f& n : out.normals) {
    const float l = length(n);
    n = l > 0 ? n / l : Vec3f(0, 0, 1);
  }
  out.vertexAttributes = mesh.vertexAttributes;
  if (splitCorners) {
    for (VertexAttribute& a : out.vertexAttributes) {
      const size_t k = size_t(a.components);
      std::vector<float> values(k * sourceVertex.size());
      for (size_t v = 0; v < sourceVertex.size(); ++v) {
        for (size_t c = 0; c < k; ++c) values[k * v + c] = a.values[k * sourceVertex[v] + c];
      }
      a.values = std::move(values);
    }
  }

  out.triangles.reserve(mesh.faceIndices.size());
  if (!mesh.faceMaterials.empty()) out.triangleMaterials.reserve(mesh.faceSizes.size());
  std::vector<uint32_t> local;
  size_t corner = 0;
  for (size_t f = 0; f < mesh.faceSizes.size(); ++f) {
    const uint32_t n = mesh.faceSizes[f];
    if (n >= 3) {
      local.clear();
      triangulatePolygon(mesh.positions, mesh.faceIndices.data() + corner, n, local);
      for (uint32_t k : local) out.triangles.push_back(cornerVertex[corner + k]);
      if (!mesh.faceMaterials.empty())
        out.triangleMaterials.insert(out.triangleMaterials.end(), local.size() / 3, mesh.faceMaterials[f]);
    }
    corner += n;
  }
  return out;
}

}  // namespace geri
