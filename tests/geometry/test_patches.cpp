// Bicubic patches: tessellated points against independent evaluations (de Casteljau for Bézier,
// the B-spline basis functions), exact normals, crack-free shared sides (a closed cube of
// bulging patches stays closed when its patches are tessellated at different rates), and the
// classic teapot with its collapsed corners.
#include "geri/core/error.h"
#include "geri/geometry/halfedge_mesh.h"
#include "geri/geometry/patches.h"
#include "scene_text.h"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

using namespace geri;

namespace {

struct P3 {
  double x, y, z;
};
P3 lerp(const P3& a, const P3& b, double t) { return {a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t}; }
P3 sub(const P3& a, const P3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
P3 crossP(const P3& a, const P3& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double norm(const P3& a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }
P3 of(const Vec3f& v) { return {v.x, v.y, v.z}; }

// de Casteljau on four points: the point at t and the tangent direction (the last segment).
P3 casteljau(std::array<P3, 4> p, double t, P3* tangent = nullptr) {
  for (int level = 3; level > 0; --level) {
    if (level == 1 && tangent) *tangent = sub(p[1], p[0]);
    for (int i = 0; i < level; ++i) p[i] = lerp(p[i], p[i + 1], t);
  }
  return p[0];
}

// A Bézier patch point by de Casteljau: rows along u first, then the column along v; the normal
// from the two tangent directions.
P3 patchPoint(const std::array<P3, 16>& g, double u, double v, P3* normal = nullptr) {
  std::array<P3, 4> column, columnU;
  for (int r = 0; r < 4; ++r) column[r] = casteljau({g[4 * r], g[4 * r + 1], g[4 * r + 2], g[4 * r + 3]}, u);
  P3 dv;
  const P3 p = casteljau(column, v, &dv);
  if (normal) {
    for (int c = 0; c < 4; ++c) columnU[c] = casteljau({g[c], g[4 + c], g[8 + c], g[12 + c]}, v);
    P3 du;
    casteljau(columnU, u, &du);
    *normal = crossP(du, dv);
  }
  return p;
}

PatchSet onePatch(const std::array<P3, 16>& g, PatchBasis basis) {
  PatchSet set;
  set.basis = basis;
  for (int i = 0; i < 16; ++i) {
    set.points.push_back(Vec3f(float(g[i].x), float(g[i].y), float(g[i].z)));
    set.patches.resize(1);
    set.patches[0][i] = uint32_t(i);
  }
  return set;
}

// A wavy, non-planar patch over [0, 3]² with float-exact control points.
std::array<P3, 16> wavyPatch() {
  std::array<P3, 16> g;
  const double heights[16] = {0, 0.5, -0.25, 0.125, 0.75, 1.5, 1, -0.5, -0.5, 2, 0.25, 0.5, 0.25, -0.75, 0.5, 1};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) g[4 * r + c] = {double(c), double(r), heights[4 * r + c]};
  return g;
}

// V − E + F over distinct undirected edges, and the edges used once (boundary) or more than twice.
struct Topology {
  long euler = 0;
  size_t boundaryEdges = 0, overusedEdges = 0;
};
Topology topologyOf(const PolygonMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  size_t offset = 0;
  std::set<uint32_t> used;
  for (uint32_t n : m.faceSizes) {
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t a = m.faceIndices[offset + i], b = m.faceIndices[offset + (i + 1) % n];
      uses[{std::min(a, b), std::max(a, b)}]++;
      used.insert(a);
    }
    offset += n;
  }
  Topology t;
  t.euler = long(used.size()) - long(uses.size()) + long(m.faceCount());
  for (const auto& [edge, count] : uses) {
    if (count == 1) t.boundaryEdges++;
    if (count > 2) t.overusedEdges++;
  }
  return t;
}

// Six patches bulging out of the faces of the cube [−1, 1]³: boundary control points on the
// cube's edges (shared by position only: each face lists its own points), inner ones pushed out.
PatchSet bulgingCube(double bulge, bool unevenFaces) {
  PatchSet set;
  const double s[4] = {-1, -1.0 / 3, 1.0 / 3, 1};
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {1, -1}) {
      // u along a, v along b with a × b = the outward normal.
      int a = (axis + 1) % 3, b = (axis + 2) % 3;
      if (sign < 0) std::swap(a, b);
      std::array<uint32_t, 16> patch;
      const double push = bulge * (unevenFaces && axis == 0 ? 3.0 : 1.0);
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
          double p[3];
          p[axis] = sign;
          p[a] = s[c];
          p[b] = s[r];
          if (r > 0 && r < 3 && c > 0 && c < 3) p[axis] += sign * push;
          patch[4 * r + c] = uint32_t(set.points.size());
          set.points.push_back(Vec3f(float(p[0]), float(p[1]), float(p[2])));
        }
      set.patches.push_back(patch);
    }
  return set;
}

PatchSet teapot() {
  std::ifstream in(std::string(GERI_SOURCE_DIR) + "/scenes/teapot.json");
  REQUIRE(in);
  const nlohmann::json scene = nlohmann::json::parse(in);
  for (const auto& object : scene["objects"])
    if (object["name"] == "teapot") {
      const auto& shape = object["shape"];
      PatchSet set;
      for (const auto& p : shape["points"]) set.points.push_back(Vec3f(p[0].get<float>(), p[1].get<float>(), p[2].get<float>()));
      for (const auto& patch : shape["patches"]) {
        std::array<uint32_t, 16> indices;
        for (int i = 0; i < 16; ++i) indices[i] = patch[i].get<uint32_t>();
        set.patches.push_back(indices);
      }
      return set;
    }
  FAIL("scenes/teapot.json has no teapot");
  return {};
}

// The corner normals' unit length, and the largest distance of any corner normal from `expected`
// over the corners at `where`.
void checkUnitNormals(const PolygonMesh& m) {
  REQUIRE(m.normals.perCorner());
  for (const Vec3f& n : m.normals.values) CHECK(std::fabs(norm(of(n)) - 1) < 1e-5);
}

}  // namespace

TEST_SUITE("patches") {
  TEST_CASE("a Bezier patch's tessellated points and normals agree with de Casteljau") {
    const std::array<P3, 16> g = wavyPatch();
    for (int rate : {1, 4, 7}) {
      const PolygonMesh m = tessellatePatches(onePatch(g, PatchBasis::Bezier), {rate, 0}, "test");
      CHECK(m.faceCount() == size_t(rate * rate));
      CHECK(m.positions.size() == size_t((rate + 1) * (rate + 1)));
      checkUnitNormals(m);
      REQUIRE(m.uvs.perCorner());
      for (size_t k = 0; k < m.cornerCount(); ++k) {
        const Vec2f uv = m.uvs.values[m.uvs.indices[k]];
        P3 n;
        const P3 expected = patchPoint(g, uv.x, uv.y, &n);
        const P3 got = of(m.positions[m.faceIndices[k]]);
        CHECK(norm(sub(got, expected)) < 1e-5);
        const P3 unit{n.x / norm(n), n.y / norm(n), n.z / norm(n)};
        CHECK(norm(sub(of(m.normals.values[m.normals.indices[k]]), unit)) < 1e-5);
      }
    }
  }

  TEST_CASE("a B-spline patch is evaluated by the B-spline basis functions") {
    // N0 … N3 of the uniform cubic B-spline on one segment.
    auto basis = [](double t, int i) {
      switch (i) {
        case 0: return (1 - t) * (1 - t) * (1 - t) / 6;
        case 1: return (3 * t * t * t - 6 * t * t + 4) / 6;
        case 2: return (-3 * t * t * t + 3 * t * t + 3 * t + 1) / 6;
        default: return t * t * t / 6;
      }
    };
    const std::array<P3, 16> g = wavyPatch();
    const PolygonMesh m = tessellatePatches(onePatch(g, PatchBasis::BSpline), {6, 0}, "test");
    CHECK(m.faceCount() == 36);
    for (size_t k = 0; k < m.cornerCount(); ++k) {
      const Vec2f uv = m.uvs.values[m.uvs.indices[k]];
      P3 expected{0, 0, 0};
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
          const double w = basis(uv.y, r) * basis(uv.x, c);
          expected = {expected.x + w * g[4 * r + c].x, expected.y + w * g[4 * r + c].y, expected.z + w * g[4 * r + c].z};
        }
      CHECK(norm(sub(of(m.positions[m.faceIndices[k]]), expected)) < 1e-5);
    }
    // Two B-spline patches sharing three rows of a 5 × 4 control net meet without a seam.
    PatchSet pair;
    pair.basis = PatchBasis::BSpline;
    for (int r = 0; r < 5; ++r)
      for (int c = 0; c < 4; ++c) pair.points.push_back(Vec3f(float(c), float(r), float((r * 7 + c * 3) % 5) * 0.25f));
    for (int first : {0, 1}) {
      std::array<uint32_t, 16> patch;
      for (int i = 0; i < 16; ++i) patch[i] = uint32_t(4 * first + i);
      pair.patches.push_back(patch);
    }
    // Together they are a 5 × 10 grid of quads: a disc with 2·5 + 2·10 boundary edges.
    const Topology t = topologyOf(tessellatePatches(pair, {5, 0}, "test"));
    CHECK(t.boundaryEdges == 30);
    CHECK(t.overusedEdges == 0);
    CHECK(t.euler == 1);
  }

  TEST_CASE("shared sides are crack-free: a cube of bulging patches stays closed at every rate") {
    for (const bool uneven : {false, true}) {
      for (const PatchTessellation& t : {PatchTessellation{1, 0}, PatchTessellation{5, 0}, PatchTessellation{0, 0.3},
                                         PatchTessellation{0, 0.07}}) {
        CAPTURE(uneven);
        CAPTURE(t.rate);
        CAPTURE(t.edgeLength);
        std::vector<uint32_t> facePatch;
        const PolygonMesh m = tessellatePatches(bulgingCube(0.3, uneven), t, "cube", &facePatch);
        CHECK(facePatch.size() == m.faceCount());
        const Topology top = topologyOf(m);
        CHECK(top.boundaryEdges == 0);
        CHECK(top.overusedEdges == 0);
        CHECK(top.euler == 2);
        const MeshValidation v = HalfEdgeMesh::validate(m);
        CHECK(v.flippedFaces == 0);
        CHECK(v.nonManifoldVertices == 0);
        CHECK(v.degenerateFaces == 0);
        checkUnitNormals(m);
        // Outward: every corner normal points away from the centre (the bulges are convex).
        size_t inward = 0;
        for (size_t k = 0; k < m.cornerCount(); ++k) {
          const P3 p = of(m.positions[m.faceIndices[k]]), n = of(m.normals.values[m.normals.indices[k]]);
          if (p.x * n.x + p.y * n.y + p.z * n.z <= 0) inward++;
        }
        CHECK(inward == 0);
      }
    }
    // With an edge length the sides get their own rates and the inside is stitched to them.
    const PolygonMesh fine = tessellatePatches(bulgingCube(0.3, true), {0, 0.07}, "cube");
    size_t triangles = 0;
    for (uint32_t n : fine.faceSizes) triangles += n == 3;
    CHECK(triangles > 0);
  }

  TEST_CASE("the teapot: collapsed corners become one vertex with a defined normal; normals point out") {
    const PatchSet set = teapot();
    REQUIRE(set.patches.size() == 32);
    REQUIRE(set.points.size() == 306);
    for (const PatchTessellation& t : {PatchTessellation{8, 0}, PatchTessellation{0, 0.1}}) {
      std::vector<uint32_t> facePatch;
      const PolygonMesh m = tessellatePatches(set, t, "teapot", &facePatch);
      checkUnitNormals(m);
      const Topology top = topologyOf(m);
      CHECK(top.overusedEdges == 0);
      // The lid's knob top (0, 0, 3.15) and the bottom's centre (0, 0, 0) are each one vertex,
      // with the normal straight up and straight down from every patch that meets there.
      for (const auto& [pole, up] : {std::pair{Vec3f(0, 0, 3.15f), 1.0f}, std::pair{Vec3f(0, 0, 0), -1.0f}}) {
        size_t vertices = 0;
        for (const Vec3f& p : m.positions) vertices += norm(sub(of(p), of(pole))) < 1e-6;
        CHECK(vertices == 1);
        size_t corners = 0;
        for (size_t k = 0; k < m.cornerCount(); ++k)
          if (norm(sub(of(m.positions[m.faceIndices[k]]), of(pole))) < 1e-6) {
            corners++;
            CHECK(m.normals.values[m.normals.indices[k]].z * up > 0.999f);
          }
        CHECK(corners >= 4);
      }
      // Body patches (4–11) face away from the axis; the bottom (28–31) faces down, turning
      // horizontal where it meets the body; the rim (0–3) is an arch over the circle r = 1.45,
      // z = 2.4 in each half-plane through the axis and faces away from it.
      size_t offset = 0;
      for (size_t f = 0; f < m.faceCount(); ++f) {
        const uint32_t patch = facePatch[f];
        for (uint32_t i = 0; i < m.faceSizes[f]; ++i) {
          const P3 p = of(m.positions[m.faceIndices[offset + i]]);
          const P3 n = of(m.normals.values[m.normals.indices[offset + i]]);
          if (patch >= 4 && patch < 12) CHECK(p.x * n.x + p.y * n.y > 0);
          if (patch >= 28) CHECK(n.z < 1e-6);
          if (patch < 4) {
            const double r = std::hypot(p.x, p.y);
            CHECK((r - 1.45) * (p.x * n.x + p.y * n.y) / r + (p.z - 2.4) * n.z > 0);
          }
        }
        offset += m.faceSizes[f];
      }
    }
  }

  TEST_CASE("a tessellation past the face limit is refused before any work") {
    std::string message;
    try {
      tessellatePatches(teapot(), {kMaxPatchRate, 0}, "teapot.json");
    } catch (const InputError& e) {
      message = e.what();
    }
    CHECK(message.find("teapot.json: tessellation: tessellating 32 patches would make about 67") != std::string::npos);
  }

  TEST_CASE("a patch collapsed to a point has no faces and is refused; parts without area leave no vertices") {
    PatchSet point;
    point.points = {Vec3f(1, 2, 3)};
    point.patches = {std::array<uint32_t, 16>{}};
    CHECK_THROWS_WITH_AS(tessellatePatches(point, {4, 0}, "p.json"),
                         "p.json: patches: the patches have no area: every face would be degenerate", InputError);
    // The teapot's poles: every vertex is used by some face.
    const PolygonMesh m = tessellatePatches(teapot(), {6, 0}, "teapot");
    std::vector<bool> used(m.positions.size(), false);
    for (uint32_t v : m.faceIndices) used[v] = true;
    CHECK(std::count(used.begin(), used.end(), false) == 0);
  }

  TEST_CASE("patch shapes in a scene, and their errors") {
    using geri::test::loadText;
    using geri::test::loadTextError;
    auto scene = [](const std::string& shape) {
      return R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "materials": {"m": {}},
                 "objects": [{"name": "p", "material": "m", "shape": )" +
             shape + "}]}";
    };
    const std::string points = R"("points": [[0,0,0],[1,0,0],[2,0,0],[3,0,0],[0,1,0],[1,1,1],[2,1,1],[3,1,0],
                                             [0,2,0],[1,2,1],[2,2,1],[3,2,0],[0,3,0],[1,3,0],[2,3,0],[3,3,0]])";
    const std::string patch = R"("patches": [[0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15]])";
    const Scene s = loadText(scene(R"({"type": "patches", )" + points + ", " + patch + R"(, "tessellation": 3})"));
    REQUIRE(s.objects.size() == 1);
    CHECK(s.objects[0].mesh.triangleCount() == 18);
    // Default rate 8.
    CHECK(loadText(scene(R"({"type": "patches", )" + points + ", " + patch + "}")).objects[0].mesh.triangleCount() == 128);

    CHECK(loadTextError(scene(R"({"type": "patches", )" + points + R"(, "patches": [[0,1,2]]})")).find(
              "a bicubic patch has 16 control point indices, not 3") != std::string::npos);
    CHECK(loadTextError(scene(R"({"type": "patches", )" + points +
                              R"(, "patches": [[0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,16]]})"))
              .find("objects[0].shape.patches[0][15]: control point index 16 is out of range (there are 16 points") !=
          std::string::npos);
    CHECK(loadTextError(scene(R"({"type": "patches", )" + points + ", " + patch + R"(, "tessellation": 2, "edge_length": 0.1})"))
              .find("give \"tessellation\" or \"edge_length\", not both") != std::string::npos);
    CHECK(loadTextError(scene(R"({"type": "patches", )" + points + ", " + patch + R"(, "basis": "nurbs"})"))
              .find("patch basis") != std::string::npos);
    CHECK(loadTextError(scene(R"({"type": "patches", )" + points + R"(, "patches": []})")).find("expected at least one patch") !=
          std::string::npos);
    CHECK(loadTextError(scene(R"({"type": "patches", )" + points + ", " + patch + R"(, "edge_length": 1e-7})"))
              .find("objects[0].shape: an edge length of 1e-07 would take 30000000 segments along patch 0; at most 1024") !=
          std::string::npos);
    CHECK(loadTextError(scene(R"({"type": "patches", )" + points + ", " + patch + R"(, "tessellation": 5000})"))
              .find("objects[0].shape.tessellation") != std::string::npos);
  }
}
