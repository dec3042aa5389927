// remesh() on a plane grid (closed-form outline, area and flatness), on bunny, 3holes, fertility
// and fandisk (edge lengths, Hausdorff distance, genus, boundary loops, manifoldness), on the
// fandisk's creases, on the smallest angle against what the creases force, and its refusals:
// option ranges (directly and through the scene parser), both targets, non-manifold input.
#include "geri/core/error.h"
#include "geri/geometry/halfedge_mesh.h"
#include "geri/geometry/mesh_io.h"
#include "geri/geometry/remesh.h"
#include "geri/geometry/surface_compare.h"
#include "geri/scene/geometry_ops.h"

#include <doctest/doctest.h>

#include "geometry/fixtures/plane_grid.h"
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace {

using geri::InputError;
using geri::PolygonMesh;
using geri::RemeshOptions;
using geri::RemeshStats;
using geri::Vec3f;

struct V3 {
  double x, y, z;
};
V3 at(const PolygonMesh& m, uint32_t v) { return {m.positions[v].x, m.positions[v].y, m.positions[v].z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double norm(V3 a) { return std::sqrt(dot(a, a)); }

PolygonMesh meshFile(const std::string& name) {
  return geri::readMesh(std::string(GERI_TEST_DATA_DIR) + "/meshes/" + name);
}

using geri::test::planeGrid;

// Each undirected edge of a triangle mesh with its one or two faces.
std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> edgeFaces(const PolygonMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> edges;
  for (uint32_t f = 0; f < m.faceCount(); ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = m.faceIndices[3 * f + k], b = m.faceIndices[3 * f + (k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  return edges;
}

V3 faceNormal(const PolygonMesh& m, uint32_t f) {
  const V3 a = at(m, m.faceIndices[3 * f]), b = at(m, m.faceIndices[3 * f + 1]), c = at(m, m.faceIndices[3 * f + 2]);
  const V3 n = cross(b - a, c - a);
  return n * (1 / norm(n));
}

// The angle in degrees between the normals of an edge's two faces (0 for a boundary edge).
double dihedral(const PolygonMesh& m, const std::vector<uint32_t>& faces) {
  if (faces.size() != 2) return 0;
  return std::acos(std::clamp(dot(faceNormal(m, faces[0]), faceNormal(m, faces[1])), -1.0, 1.0)) * 180 / M_PI;
}

double fractionInRange(const PolygonMesh& m, double target) {
  size_t inside = 0, total = 0;
  for (const auto& [edge, faces] : edgeFaces(m)) {
    const double l = norm(at(m, edge.first) - at(m, edge.second));
    inside += l >= 0.8 * target && l <= 4.0 / 3.0 * target;
    ++total;
  }
  return double(inside) / double(total);
}

double surfaceArea(const PolygonMesh& m) {
  double area = 0;
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    const V3 a = at(m, m.faceIndices[3 * f]), b = at(m, m.faceIndices[3 * f + 1]), c = at(m, m.faceIndices[3 * f + 2]);
    area += 0.5 * norm(cross(b - a, c - a));
  }
  return area;
}

// The output is a clean manifold: validation finds nothing to repair or refuse.
void checkClean(const PolygonMesh& m) {
  const geri::MeshValidation v = geri::HalfEdgeMesh::validate(m);
  CHECK(v.nonManifoldEdges == 0);
  CHECK(v.nonManifoldVertices == 0);
  CHECK(v.degenerateFaces == 0);
  CHECK(v.flippedFaces == 0);
  CHECK(v.isolatedVertices == 0);
  CHECK(v.orientable);
}

double pointSegmentDistance(V3 p, V3 a, V3 b) {
  const V3 ab = b - a;
  const double t = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
  return norm(p - (a + ab * t));
}

std::string problemOf(const std::string& json) {
  try {
    geri::parseGeometryOpOptions(json, "test");
    return "";
  } catch (const InputError& e) {
    return e.what();
  }
}

}  // namespace

TEST_SUITE("remesh") {
  TEST_CASE("a plane grid stays the unit square: flat, same area, corners and outline kept") {
    RemeshOptions options;
    options.edgeLength = 0.05;
    RemeshStats stats;
    const PolygonMesh out = geri::remesh(planeGrid(8), options, "grid", &stats);
    checkClean(out);
    CAPTURE(stats.splits);
    CAPTURE(stats.collapses);
    CAPTURE(stats.flips);
    CAPTURE(fractionInRange(out, 0.05));
    CHECK(stats.splits > 0);
    CHECK(stats.targetLength == 0.05);
    // Area of the unit square; about 1 / (√3/4 · 0.05²) ≈ 924 equilateral faces.
    CHECK(surfaceArea(out) == doctest::Approx(1.0).epsilon(1e-5));
    CHECK(out.faceCount() > 800);
    CHECK(out.faceCount() < 1050);
    for (const Vec3f& p : out.positions) CHECK(p.z == 0.0f);
    const geri::HalfEdgeMesh he = geri::HalfEdgeMesh::fromPolygons(out, "out");
    const std::vector<std::vector<uint32_t>> loops = he.boundaryLoops();
    REQUIRE(loops.size() == 1);
    for (uint32_t h : loops[0]) {
      const Vec3f& p = he.position(he.target(h));
      CHECK(std::min({std::abs(p.x), std::abs(p.y), std::abs(p.x - 1), std::abs(p.y - 1)}) < 1e-6f);
    }
    for (const Vec3f corner : {Vec3f{0, 0, 0}, Vec3f{1, 0, 0}, Vec3f{0, 1, 0}, Vec3f{1, 1, 0}})
      CHECK(std::count(out.positions.begin(), out.positions.end(), corner) == 1);
    CHECK(fractionInRange(out, 0.05) >= 0.95);
  }

  TEST_CASE("genus, boundary loops and edge lengths on bunny, 3holes, fertility, fandisk and an opened bunny") {
    struct Case {
      std::string name;
      PolygonMesh mesh;
      long genus;  // the models' known genus
      double featureAngle = 45;
      double hausdorff = 0.5;  // the bound, in target lengths
    };
    // The scanned bunny has 244 edges sharper than 45° (scanner noise, not creases), whose fixed
    // corners leave short edges and slivers around them: at 60° 59 remain. Its noise spikes are
    // what the Hausdorff distance measures there (0.72 L measured).
    std::vector<Case> cases = {{"bunny.off", meshFile("bunny.off"), 0, 60, 0.8},
                               {"3holes.off", meshFile("3holes.off"), 3},
                               {"fertility.off", meshFile("fertility.off"), 4},
                               {"fandisk.off", meshFile("fandisk.off"), 0}};
    // The bunny with every face whose centroid lies in the lowest fifth of its height removed.
    PolygonMesh opened = cases[0].mesh;
    {
      float lo = INFINITY, hi = -INFINITY;
      for (const Vec3f& p : opened.positions) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
      std::vector<uint32_t> kept;
      for (size_t f = 0; f < opened.faceCount(); ++f) {
        float y = 0;
        for (int k = 0; k < 3; ++k) y += opened.positions[opened.faceIndices[3 * f + k]].y / 3;
        if (y > lo + 0.2f * (hi - lo)) kept.insert(kept.end(), &opened.faceIndices[3 * f], &opened.faceIndices[3 * f + 3]);
      }
      opened.faceIndices = kept;
      opened.faceSizes.assign(kept.size() / 3, 3);
    }
    // Its cut is a zigzag of input edges, which edges of length L cut across (1.02 L measured).
    cases.push_back({"opened bunny", opened, 0, 60, 1.2});
    for (const Case& c : cases) {
      CAPTURE(c.name);
      const geri::HalfEdgeMesh in = geri::HalfEdgeMesh::fromPolygons(c.mesh, c.name);
      REQUIRE(in.genus() == c.genus);
      const size_t loops = in.boundaryLoops().size();
      if (c.name == "opened bunny") REQUIRE(loops >= 1);
      RemeshOptions options;
      options.targetFaces = 6000;
      options.featureAngle = c.featureAngle;
      RemeshStats stats;
      const PolygonMesh out = geri::remesh(c.mesh, options, c.name, &stats);
      checkClean(out);
      const geri::HalfEdgeMesh result = geri::HalfEdgeMesh::fromPolygons(out, "out");
      CHECK(result.genus() == c.genus);
      CHECK(result.boundaryLoops().size() == loops);
      CHECK(result.connectedComponents() == in.connectedComponents());
      // About the faces asked for (equilateral triangles covering the area).
      CHECK(double(out.faceCount()) == doctest::Approx(6000).epsilon(0.2));
      const double spread = fractionInRange(out, stats.targetLength);
      CAPTURE(spread);
      CHECK(spread >= 0.95);
      geri::SurfaceCompareOptions compare;
      compare.samplesPerSurface = 20000;
      const geri::SurfaceDistance d = geri::compareSurfaces(c.mesh, out, compare);
      const double hausdorff = d.hausdorff * d.diagonal / stats.targetLength;  // in target lengths
      CAPTURE(hausdorff);
      CHECK(hausdorff < c.hausdorff);
    }
  }

  TEST_CASE("no triangle's angle is smaller than the creases force, up to Delaunay refinement's bound") {
    // A triangle inside the sector between two crease edges that meet at a fixed corner has at
    // most their angle there, so the input's smallest angle between two feature edges at one
    // vertex is what the creases force; elsewhere the bound is the 20.7° that Delaunay refinement
    // guarantees in the plane (Ruppert 1995, "A Delaunay Refinement Algorithm for Quality 2-D Mesh
    // Generation"). The target length is bench/remesh-peers': as many equilateral faces as the
    // input has. (The angle flips were added for these cases: without them 3holes had a 13.7°
    // and the fandisk an 18.5° triangle between nearby creases.)
    for (const std::string name : {"3holes.off", "fandisk.off"}) {
      CAPTURE(name);
      const PolygonMesh in = meshFile(name);
      RemeshOptions options;
      options.targetFaces = in.faceCount();
      options.featureAngle = 45;
      double forced = 180;  // degrees
      std::map<uint32_t, std::vector<uint32_t>> creaseNeighbours;
      for (const auto& [edge, faces] : edgeFaces(in))
        if (faces.size() == 1 || dihedral(in, faces) > options.featureAngle) {
          creaseNeighbours[edge.first].push_back(edge.second);
          creaseNeighbours[edge.second].push_back(edge.first);
        }
      for (const auto& [v, neighbours] : creaseNeighbours)
        for (size_t i = 0; i < neighbours.size(); ++i)
          for (size_t j = i + 1; j < neighbours.size(); ++j) {
            const V3 u = at(in, neighbours[i]) - at(in, v), w = at(in, neighbours[j]) - at(in, v);
            forced = std::min(forced, std::atan2(norm(cross(u, w)), dot(u, w)) * 180 / M_PI);
          }
      // Half a degree for the corners' float coordinates and the feature vertices' projection.
      const double bound = std::min(forced, 20.7) - 0.5;
      const PolygonMesh out = geri::remesh(in, options, name);
      checkClean(out);
      double smallest = 180;
      for (uint32_t f = 0; f < out.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) {
          const V3 p = at(out, out.faceIndices[3 * f + k]), q = at(out, out.faceIndices[3 * f + (k + 1) % 3]),
                   r = at(out, out.faceIndices[3 * f + (k + 2) % 3]);
          smallest = std::min(smallest, std::atan2(norm(cross(q - p, r - p)), dot(q - p, r - p)) * 180 / M_PI);
        }
      CAPTURE(forced);
      CAPTURE(smallest);
      CHECK(smallest >= bound);
    }
  }

  TEST_CASE("the fandisk's creases stay sharp") {
    const PolygonMesh fandisk = meshFile("fandisk.off");
    RemeshOptions options;
    options.targetFaces = 8000;
    options.featureAngle = 40;
    RemeshStats stats;
    const PolygonMesh out = geri::remesh(fandisk, options, "fandisk", &stats);
    const double target = stats.targetLength;
    struct Segment {
      V3 a, b;
      double angle;
    };
    std::vector<Segment> outEdges;
    for (const auto& [edge, faces] : edgeFaces(out))
      outEdges.push_back({at(out, edge.first), at(out, edge.second), dihedral(out, faces)});
    // For each input crease edge: the distance from its midpoint to the nearest output edge, and
    // that edge's dihedral angle.
    auto nearestEdges = [&](const std::vector<Segment>& edges, std::vector<double>& distance, std::vector<double>& angle) {
      for (const auto& [edge, faces] : edgeFaces(fandisk)) {
        if (dihedral(fandisk, faces) <= options.featureAngle) continue;
        const V3 mid = (at(fandisk, edge.first) + at(fandisk, edge.second)) * 0.5;
        double best = INFINITY, bestAngle = 0;
        for (const Segment& s : edges) {
          const double d = pointSegmentDistance(mid, s.a, s.b);
          if (d < best) best = d, bestAngle = s.angle;
        }
        distance.push_back(best);
        angle.push_back(bestAngle);
      }
    };
    std::vector<double> distance, angle;
    nearestEdges(outEdges, distance, angle);
    const size_t creases = distance.size();
    const size_t sharp = size_t(std::count_if(angle.begin(), angle.end(), [&](double a) { return a > options.featureAngle; }));
    CAPTURE(creases);
    CAPTURE(sharp);
    CHECK(stats.featureEdgesIn == creases);
    CHECK(creases > 500);
    CHECK(*std::max_element(distance.begin(), distance.end()) < 0.05 * target);
    CHECK(double(sharp) >= 0.99 * double(creases));
    // Without keep_features the creases are cut across: most crease midpoints are far from any edge.
    options.keepFeatures = false;
    const PolygonMesh rounded = geri::remesh(fandisk, options, "fandisk");
    std::vector<Segment> roundedEdges;
    for (const auto& [edge, faces] : edgeFaces(rounded))
      roundedEdges.push_back({at(rounded, edge.first), at(rounded, edge.second), dihedral(rounded, faces)});
    std::vector<double> roundedDistance, roundedAngle;
    nearestEdges(roundedEdges, roundedDistance, roundedAngle);
    const size_t near = size_t(std::count_if(roundedDistance.begin(), roundedDistance.end(),
                                             [&](double d) { return d < 0.05 * target; }));
    CAPTURE(near);
    CHECK(near < creases / 2);
  }

  TEST_CASE("the result does not depend on the thread count") {
    const PolygonMesh bunny = meshFile("bunny.off");
    RemeshOptions options;
    options.targetFaces = 3000;
    options.iterations = 4;
    const PolygonMesh many = geri::remesh(bunny, options, "bunny");
    PolygonMesh one;
    {
      tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
      one = geri::remesh(bunny, options, "bunny");
    }
    CHECK(one.faceIndices == many.faceIndices);
    CHECK(one.positions == many.positions);
  }

  TEST_CASE("faces of collinear corners end the splitting instead of multiplying") {
    // At this edge length the bunny's split pass met a face of collinear corners and split
    // without end; such faces' edges are left to the collapses now.
    RemeshOptions options;
    options.edgeLength = 0.00439307;
    options.iterations = 1;
    RemeshStats stats;
    const PolygonMesh out = geri::remesh(meshFile("bunny.off"), options, "bunny", &stats);
    CHECK(stats.splits < 10000);
    CHECK(out.faceCount() < 10000);
    checkClean(out);
  }

  TEST_CASE("bad parameters and input are refused with one message") {
    const PolygonMesh grid = planeGrid(2);
    RemeshOptions options;
    options.iterations = 0;
    CHECK_THROWS_WITH_AS(geri::remesh(grid, options, "grid"), doctest::Contains("iterations is out of range; expected 1 to 100"), InputError);
    options = {};
    options.featureAngle = 180;
    CHECK_THROWS_WITH_AS(geri::remesh(grid, options, "grid"), doctest::Contains("expected in (0, 180)"), InputError);
    options = {};
    options.edgeLength = 0.1;
    options.targetFaces = 100;
    CHECK_THROWS_WITH_AS(geri::remesh(grid, options, "grid"), doctest::Contains("not both"), InputError);
    options = {};
    options.edgeLength = 1e-6;  // 4·10¹¹ faces for the unit square
    CHECK_THROWS_WITH_AS(geri::remesh(grid, options, "grid"), doctest::Contains("more than the 33554432 allowed"), InputError);
    // Three faces on one edge: not a manifold.
    PolygonMesh fin;
    fin.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    fin.faceIndices = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    fin.faceSizes = {3, 3, 3};
    CHECK_THROWS_WITH_AS(geri::remesh(fin, {}, "fin.obj"), doctest::Contains("fin.obj"), InputError);
    CHECK_THROWS_WITH_AS(geri::remesh(fin, {}, "fin.obj"), doctest::Contains("cannot remesh"), InputError);

    // Through the scene parser: the range, named as the command line names the key.
    CHECK(problemOf(R"({"op": "remesh", "edge_length": 0.5, "iterations": 3, "feature_angle": 30})") == "");
    CHECK(problemOf(R"({"op": "remesh", "edge_length": 0})").find("expected > 0") != std::string::npos);
    CHECK(problemOf(R"({"op": "remesh", "iterations": 101})").find("expected 1 to 100") != std::string::npos);
    CHECK(problemOf(R"({"op": "remesh", "feature_angle": 0})").find("expected in (0, 180)") != std::string::npos);
    CHECK(problemOf(R"({"op": "remesh", "target_faces": 0})").find("expected ≥ 1") != std::string::npos);
    CHECK(problemOf(R"({"op": "remesh", "edge_length": 1, "target_faces": 10})").find("not both") != std::string::npos);
  }
}
