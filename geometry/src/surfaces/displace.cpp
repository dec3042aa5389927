#include "geri/geometry/displace.h"

#include "geri/core/error.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace geri {

float HeightField::at(float u, float v) const {
  if (width <= 0 || height <= 0) return 0.0f;
  // Texel centres at (i + ½)/width across and (j + ½)/height down.
  const float x = (u - std::floor(u)) * float(width) - 0.5f;
  const float y = ((1.0f - v) - std::floor(1.0f - v)) * float(height) - 0.5f;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const float fx = x - float(x0), fy = y - float(y0);
  auto texel = [&](int i, int j) {
    i = ((i % width) + width) % width;
    j = ((j % height) + height) % height;
    return values[size_t(j) * size_t(width) + size_t(i)];
  };
  return (1 - fy) * ((1 - fx) * texel(x0, y0) + fx * texel(x0 + 1, y0)) +
         fy * ((1 - fx) * texel(x0, y0 + 1) + fx * texel(x0 + 1, y0 + 1));
}

namespace {

struct Triangle {
  uint32_t v[3];   // positions
  uint32_t uv[3];  // into the UV list
  int32_t material = -1;
};

// Angle-weighted vertex normals of a triangle list (Thürmer & Wüthrich 1998).
std::vector<Vec3f> vertexNormals(const std::vector<Vec3f>& p, const std::vector<Triangle>& tris) {
  std::vector<Vec3f> n(p.size(), Vec3f(0.0f));
  for (const Triangle& t : tris) {
    const Vec3f face = cross(p[t.v[1]] - p[t.v[0]], p[t.v[2]] - p[t.v[0]]);
    const float l = length(face);
    if (!(l > 0)) continue;
    for (int k = 0; k < 3; ++k) {
      const Vec3f a = p[t.v[(k + 1) % 3]] - p[t.v[k]], b = p[t.v[(k + 2) % 3]] - p[t.v[k]];
      const float la = length(a), lb = length(b);
      if (!(la > 0 && lb > 0)) continue;
      const float angle = std::acos(std::clamp(dot(a, b) / (la * lb), -1.0f, 1.0f));
      n[t.v[k]] += face * (angle / l);
    }
  }
  for (Vec3f& x : n) {
    const float l = length(x);
    if (l > 0) x = x / l;
  }
  return n;
}

}  // namespace

PolygonMesh displace(const PolygonMesh& mesh, const DisplaceOptions& options, const std::string& source) {
  if (!(std::fabs(options.scale) <= 1e6f) || !(std::fabs(options.offset) <= 1e6f))
    throw InputError({source, 0, 0, "scale"}, "displace: scale and offset must lie in -1e6 to 1e6");
  if (!(options.edgeLength >= 0) || !(options.edgePixels >= 0))
    throw InputError({source, 0, 0, "edge_length"}, "displace: edge_length and edge_pixels must be > 0, or 0 for none");
  if (mesh.uvs.empty()) throw InputError({source, 0, 0, ""}, "displace needs texture coordinates (UVs) on the mesh; it has none");
  if (!options.texture) throw InputError({source, 0, 0, ""}, "displace needs a texture");
  if (options.edgePixels > 0 && !options.pixelsBetween)
    throw InputError({source, 0, 0, "edge_pixels"}, "displace: edge_pixels needs a camera (use it in a scene, or give edge_length)");
  const HeightField& field = *options.texture;
  std::vector<Vec3f> positions = mesh.positions;
  std::vector<Vec2f> uvs = mesh.uvs.values;
  // Vertex colours per vertex (a per-corner one's first corner gives its vertex the colour);
  // split edges' midpoints get the mean of their ends.
  std::vector<Vec3f> colors;
  if (!mesh.colors.perCorner()) {
    colors = mesh.colors.values;
  } else {
    colors.assign(positions.size(), Vec3f(-1.0f));
    for (size_t c = mesh.faceIndices.size(); c-- > 0;)
      colors[mesh.faceIndices[c]] = mesh.colors.values[mesh.colors.indices[c]];
    for (Vec3f& color : colors)
      if (color.x < 0.0f) color = Vec3f(1.0f);  // a vertex no face uses
  }
  // Fan the polygons into triangles, keeping each corner's UV index.
  std::vector<Triangle> tris;
  for (size_t f = 0, c = 0; f < mesh.faceCount(); c += mesh.faceSizes[f], ++f) {
    auto uvOf = [&](size_t corner) { return mesh.uvs.perCorner() ? mesh.uvs.indices[corner] : mesh.faceIndices[corner]; };
    const int32_t material = mesh.faceMaterials.empty() ? -1 : mesh.faceMaterials[f];
    for (uint32_t k = 1; k + 1 < mesh.faceSizes[f]; ++k)
      tris.push_back({{mesh.faceIndices[c], mesh.faceIndices[c + k], mesh.faceIndices[c + k + 1]},
                      {uvOf(c), uvOf(c + k), uvOf(c + k + 1)},
                      material});
  }
  // One UV per vertex for its height: the first corner's.
  std::vector<uint32_t> vertexUv(positions.size(), UINT32_MAX);
  for (const Triangle& t : tris)
    for (int k = 0; k < 3; ++k)
      if (vertexUv[t.v[k]] == UINT32_MAX) vertexUv[t.v[k]] = t.uv[k];
  auto heightOf = [&](uint32_t v) {
    const Vec2f uv = vertexUv[v] == UINT32_MAX ? Vec2f() : uvs[vertexUv[v]];
    return options.scale * field.at(uv.x, uv.y) + options.offset;
  };

  const bool inPixels = options.edgePixels > 0;
  if (options.edgeLength > 0 || inPixels) {
    auto tooLong = [&](const Vec3f& a, const Vec3f& b) {
      return inPixels ? options.pixelsBetween(a, b) > options.edgePixels : length(a - b) > options.edgeLength;
    };
    // Rounds of splitting every edge too long once displaced (by the normals of the current
    // mesh), each edge at its midpoint, shared by both faces; a face then splits by how many
    // of its edges did (1: two triangles, 2: three, 3: four), so the mesh stays conforming.
    // Each round needs edges, not one-rings, of a mesh that the previous round changed: a map
    // from edge to midpoint, rather than the shared vertex adjacency, which would be rebuilt per round.
    for (int round = 0; round < 32; ++round) {
      const std::vector<Vec3f> normals = vertexNormals(positions, tris);
      auto displaced = [&](uint32_t v) { return positions[v] + heightOf(v) * normals[v]; };
      std::unordered_map<uint64_t, uint32_t> midpoints;  // edge (low, high) → new vertex
      std::unordered_map<uint64_t, uint32_t> midpointUvs;  // (uv low, uv high) → new UV
      auto key = [](uint32_t a, uint32_t b) { return (uint64_t(std::min(a, b)) << 32) | std::max(a, b); };
      size_t splits = 0;
      for (const Triangle& t : tris)
        for (int k = 0; k < 3; ++k) {
          const uint32_t a = t.v[k], b = t.v[(k + 1) % 3];
          if (midpoints.count(key(a, b))) continue;
          if (tooLong(displaced(a), displaced(b))) {
            midpoints[key(a, b)] = UINT32_MAX;
            ++splits;
          }
        }
      if (splits == 0) break;
      if (tris.size() + 3 * splits > options.maxFaces) break;
      for (auto& [edge, vertex] : midpoints) {
        const uint32_t a = uint32_t(edge >> 32), b = uint32_t(edge & 0xffffffffu);
        vertex = uint32_t(positions.size());
        positions.push_back(0.5f * (positions[a] + positions[b]));
        if (!colors.empty()) colors.push_back(0.5f * (colors[a] + colors[b]));
        vertexUv.push_back(UINT32_MAX);
      }
      auto midUv = [&](uint32_t a, uint32_t b) {
        const uint64_t k = key(a, b);
        auto it = midpointUvs.find(k);
        if (it != midpointUvs.end()) return it->second;
        const uint32_t index = uint32_t(uvs.size());
        uvs.push_back(Vec2f(0.5f * (uvs[a].x + uvs[b].x), 0.5f * (uvs[a].y + uvs[b].y)));
        midpointUvs[k] = index;
        return index;
      };
      std::vector<Triangle> next;
      next.reserve(tris.size() * 2);
      for (const Triangle& t : tris) {
        uint32_t m[3], mu[3];
        int count = 0;
        for (int k = 0; k < 3; ++k) {
          auto it = midpoints.find(key(t.v[k], t.v[(k + 1) % 3]));
          m[k] = it == midpoints.end() ? UINT32_MAX : it->second;
          mu[k] = m[k] == UINT32_MAX ? UINT32_MAX : midUv(t.uv[k], t.uv[(k + 1) % 3]);
          count += m[k] != UINT32_MAX;
        }
        if (count == 0) {
          next.push_back(t);
        } else if (count == 3) {
          next.push_back({{t.v[0], m[0], m[2]}, {t.uv[0], mu[0], mu[2]}, t.material});
          next.push_back({{m[0], t.v[1], m[1]}, {mu[0], t.uv[1], mu[1]}, t.material});
          next.push_back({{m[2], m[1], t.v[2]}, {mu[2], mu[1], t.uv[2]}, t.material});
          next.push_back({{m[0], m[1], m[2]}, {mu[0], mu[1], mu[2]}, t.material});
        } else {
          // Rotate so that edge 0 (v0 → v1) is split; then edge 1 or 2 may be split too.
          int r = 0;
          while (m[r] == UINT32_MAX) ++r;
          const uint32_t v0 = t.v[r], v1 = t.v[(r + 1) % 3], v2 = t.v[(r + 2) % 3];
          const uint32_t u0 = t.uv[r], u1 = t.uv[(r + 1) % 3], u2 = t.uv[(r + 2) % 3];
          const uint32_t m01 = m[r], m12 = m[(r + 1) % 3], m20 = m[(r + 2) % 3];
          const uint32_t n01 = mu[r], n12 = mu[(r + 1) % 3], n20 = mu[(r + 2) % 3];
          if (count == 1) {
            next.push_back({{v0, m01, v2}, {u0, n01, u2}, t.material});
            next.push_back({{m01, v1, v2}, {n01, u1, u2}, t.material});
          } else if (m12 != UINT32_MAX) {  // edges 0 and 1
            next.push_back({{v0, m01, v2}, {u0, n01, u2}, t.material});
            next.push_back({{m01, v1, m12}, {n01, u1, n12}, t.material});
            next.push_back({{m01, m12, v2}, {n01, n12, u2}, t.material});
          } else {  // edges 0 and 2
            next.push_back({{v0, m01, m20}, {u0, n01, n20}, t.material});
            next.push_back({{m01, v1, v2}, {n01, u1, u2}, t.material});
            next.push_back({{m01, v2, m20}, {n01, u2, n20}, t.material});
          }
        }
      }
      tris.swap(next);
      for (const Triangle& t : tris)
        for (int k = 0; k < 3; ++k)
          if (vertexUv[t.v[k]] == UINT32_MAX) vertexUv[t.v[k]] = t.uv[k];
    }
  }

  const std::vector<Vec3f> normals = vertexNormals(positions, tris);
  PolygonMesh out;
  out.positions.resize(positions.size());
  for (uint32_t v = 0; v < positions.size(); ++v) out.positions[v] = positions[v] + heightOf(v) * normals[v];
  out.uvs.values = std::move(uvs);
  out.colors.values = std::move(colors);
  for (const Triangle& t : tris) {
    out.faceSizes.push_back(3);
    for (int k = 0; k < 3; ++k) {
      out.faceIndices.push_back(t.v[k]);
      out.uvs.indices.push_back(t.uv[k]);
    }
  }
  if (!mesh.faceMaterials.empty()) {
    for (const Triangle& t : tris) out.faceMaterials.push_back(t.material);
    out.materials = mesh.materials;
  }
  return out;
}

}  // namespace geri
