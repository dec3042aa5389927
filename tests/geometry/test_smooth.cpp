// The smooth op (smooth.h): noise on a sphere falls with the iterations, Taubin keeps the volume
// where the plain Laplacian shrinks it, planes stay planes, boundaries and creases stay where
// they are, and bad parameters are refused with their range by the parser, the scene loader and
// `geri mesh smooth`.
#include "geri/core/error.h"
#include "geri/geometry/mesh_io.h"
#include "geri/geometry/mesh_write.h"
#include "geri/geometry/pipeline.h"
#include "geri/geometry/smooth.h"
#include "geri/scene/geometry_ops.h"

#include <doctest/doctest.h>

#include "scene_text.h"
#include "scratch_dir.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <utility>
#include <vector>

using namespace geri;

namespace {

// A number in [-1, 1) from a seeded generator (std::mt19937's sequence is fixed by the standard;
// the distributions are not, so none is used).
struct Noise {
  std::mt19937 generator;
  explicit Noise(uint32_t seed) : generator(seed) {}
  double operator()() { return double(generator()) / 2147483648.0 - 1.0; }
};

// The octahedron's faces split `levels` times at their edge midpoints, projected onto the sphere
// of `radius`: closed, manifold, 8·4^levels triangles.
PolygonMesh sphere(int levels, double radius) {
  std::vector<std::array<double, 3>> points = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<uint32_t> triangles = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      std::array<double, 3> m;
      for (int i = 0; i < 3; ++i) m[size_t(i)] = 0.5 * (points[a][size_t(i)] + points[b][size_t(i)]);
      const double l = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
      for (double& c : m) c /= l;
      points.push_back(m);
      return midpoints[key] = uint32_t(points.size() - 1);
    };
    std::vector<uint32_t> finer;
    for (size_t t = 0; t < triangles.size(); t += 3) {
      const uint32_t a = triangles[t], b = triangles[t + 1], c = triangles[t + 2];
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      finer.insert(finer.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
    }
    triangles.swap(finer);
  }
  PolygonMesh mesh;
  for (const auto& p : points) mesh.positions.push_back({float(radius * p[0]), float(radius * p[1]), float(radius * p[2])});
  mesh.faceIndices = triangles;
  mesh.faceSizes.assign(triangles.size() / 3, 3);
  return mesh;
}

// Every vertex moved along its radius by up to ±amplitude.
void addRadialNoise(PolygonMesh& mesh, double amplitude, uint32_t seed) {
  Noise noise(seed);
  for (Vec3f& p : mesh.positions) {
    const double scale = 1 + amplitude * noise() / length(p);
    p = p * float(scale);
  }
}

// Root mean square of |p| − r.
double radiusError(const PolygonMesh& mesh, double r) {
  double sum = 0;
  for (const Vec3f& p : mesh.positions) sum += (double(length(p)) - r) * (double(length(p)) - r);
  return std::sqrt(sum / double(mesh.positions.size()));
}

// The enclosed volume of a closed, outward-oriented triangle mesh (divergence theorem).
double volume(const PolygonMesh& mesh) {
  double v = 0;
  for (size_t t = 0; t < mesh.faceIndices.size(); t += 3) {
    const Vec3f a = mesh.positions[mesh.faceIndices[t]], b = mesh.positions[mesh.faceIndices[t + 1]],
                c = mesh.positions[mesh.faceIndices[t + 2]];
    v += double(dot(a, cross(b, c))) / 6.0;
  }
  return v;
}

// An n × n grid of squares on [0, 1]², each split into two triangles, z = 0; interior vertices
// jittered in the plane by up to ±jitter of a cell.
PolygonMesh grid(int n, double jitter, uint32_t seed) {
  PolygonMesh mesh;
  Noise noise(seed);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const bool inside = i > 0 && j > 0 && i < n && j < n;
      const double x = (i + (inside ? jitter * noise() : 0)) / n, y = (j + (inside ? jitter * noise() : 0)) / n;
      mesh.positions.push_back({float(x), float(y), 0.0f});
    }
  auto at = [n](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      mesh.faceIndices.insert(mesh.faceIndices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh.faceIndices.insert(mesh.faceIndices.end(), {at(i, j), at(i + 1, j + 1), at(i, j + 1)});
      mesh.faceSizes.insert(mesh.faceSizes.end(), {3, 3});
    }
  return mesh;
}

bool onGridBoundary(const Vec3f& original) {
  return original.x == 0 || original.y == 0 || original.x == 1 || original.y == 1;
}

// The unit cube [-½, ½]³ with each side an n × n grid of triangle pairs, vertices shared
// between sides.
PolygonMesh cube(int n) {
  PolygonMesh mesh;
  std::map<std::array<int, 3>, uint32_t> index;
  auto vertex = [&](std::array<int, 3> g) {
    auto it = index.find(g);
    if (it != index.end()) return it->second;
    mesh.positions.push_back({float(g[0]) / float(n) - 0.5f, float(g[1]) / float(n) - 0.5f, float(g[2]) / float(n) - 0.5f});
    return index[g] = uint32_t(mesh.positions.size() - 1);
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          auto g = [&](int a, int b) {
            std::array<int, 3> p{};
            p[size_t(axis)] = side * n;
            p[size_t(u)] = a;
            p[size_t(v)] = b;
            return vertex(p);
          };
          const uint32_t q[4] = {g(i, j), g(i + 1, j), g(i + 1, j + 1), g(i, j + 1)};
          // Outward: (u, v, axis) is right-handed, so counter-clockwise in (u, v) faces +axis.
          if (side == 1)
            mesh.faceIndices.insert(mesh.faceIndices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
          else
            mesh.faceIndices.insert(mesh.faceIndices.end(), {q[0], q[2], q[1], q[0], q[3], q[2]});
          mesh.faceSizes.insert(mesh.faceSizes.end(), {3, 3});
        }
    }
  return mesh;
}

SmoothOptions withMethod(SmoothMethod method, int iterations) {
  SmoothOptions o;
  o.method = method;
  o.iterations = iterations;
  return o;
}

std::string parseError(const std::string& json) {
  try {
    parseGeometryOpOptions(json, "test");
    return "(accepted)";
  } catch (const InputError& e) {
    return e.what();
  }
}

// Runs the geri binary with `arguments`; its exit status, its stderr in `err`.
int runGeri(const test::ScratchDir& dir, const std::string& arguments, std::string* err) {
  const std::string errFile = dir.path("stderr.txt");
  const int status = std::system((std::string("'") + GERI_BINARY + "' " + arguments + " 2>'" + errFile + "' >/dev/null").c_str());
  std::ifstream in(errFile);
  std::ostringstream text;
  text << in.rdbuf();
  *err = text.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_SUITE("smooth") {
  TEST_CASE("a noisy sphere's radius error falls with the iterations") {
    // 1 % radial noise on a sphere of radius 1 (16 386 vertices, mean edge about 0.03). Noise
    // this large makes some edges look like creases (which smoothing would keep), so creases are
    // smoothed too here.
    PolygonMesh noisy = sphere(6, 1.0);
    addRadialNoise(noisy, 0.01, 7);
    const double initial = radiusError(noisy, 1.0);
    CHECK(initial == doctest::Approx(0.01 / std::sqrt(3.0)).epsilon(0.05));  // RMS of U(−a, a) is a/√3
    SmoothStats held;
    smooth(noisy, {}, "sphere", &held);
    MESSAGE("crease vertices held by default on the noisy sphere: ", held.fixedCrease);
    // Taubin (the default): the error against the true radius falls at each step count.
    double previous = initial;
    for (int iterations : {1, 2, 5, 10, 20}) {
      SmoothOptions o;
      o.keepCreases = false;
      o.iterations = iterations;
      const double e = radiusError(smooth(noisy, o, "sphere"), 1.0);
      CAPTURE(iterations);
      CAPTURE(e);
      MESSAGE("taubin ", iterations, " iterations: RMS radius error ", e);
      CHECK(e < previous);
      previous = e;
    }
    CHECK(previous < 0.4 * initial);  // 20 iterations: measured 0.0019 against 0.0058
    // The Laplacian with either weights: against the mean radius of the result (it shrinks).
    for (SmoothMethod method : {SmoothMethod::Laplacian, SmoothMethod::Cotan}) {
      SmoothOptions o = withMethod(method, 10);
      o.keepCreases = false;
      const PolygonMesh s = smooth(noisy, o, "sphere");
      double mean = 0;
      for (const Vec3f& p : s.positions) mean += length(p);
      mean /= double(s.positions.size());
      MESSAGE("method ", int(method), " 10 iterations: RMS about the mean radius ", radiusError(s, mean), " mean ", mean);
      CHECK(radiusError(s, mean) < 0.25 * initial);  // measured 0.0011 and 0.0012 against 0.0058
    }
  }

  TEST_CASE("taubin keeps the volume within 1 % where the plain Laplacian shrinks it by more than 10 %") {
    PolygonMesh noisy = sphere(5, 1.0);  // 4 098 vertices
    addRadialNoise(noisy, 0.01, 11);
    const double before = volume(noisy);
    CHECK(before == doctest::Approx(4.0 / 3.0 * M_PI).epsilon(0.01));
    SmoothOptions taubin;
    taubin.iterations = 50;
    taubin.keepCreases = false;
    SmoothOptions laplacian = withMethod(SmoothMethod::Laplacian, 50), cotan = withMethod(SmoothMethod::Cotan, 50);
    laplacian.keepCreases = cotan.keepCreases = false;
    const double afterTaubin = volume(smooth(noisy, taubin, "sphere"));
    const double afterLaplacian = volume(smooth(noisy, laplacian, "sphere"));
    const double afterCotan = volume(smooth(noisy, cotan, "sphere"));
    SmoothOptions taubinCotan = taubin;
    taubinCotan.weights = SmoothWeights::Cotan;
    const double afterTaubinCotan = volume(smooth(noisy, taubinCotan, "sphere"));
    MESSAGE("volume ratios after 50 iterations: taubin ", afterTaubin / before, ", taubin cotan ",
            afterTaubinCotan / before, ", laplacian ", afterLaplacian / before, ", cotan ", afterCotan / before);
    // Measured: taubin +0.70 %, with cotan weights +0.66 %; laplacian −13.0 %, cotan −12.2 %.
    CHECK(std::abs(afterTaubin / before - 1) < 0.01);
    CHECK(std::abs(afterTaubinCotan / before - 1) < 0.01);
    CHECK(afterLaplacian / before < 0.9);
    CHECK(afterCotan / before < 0.9);
  }

  TEST_CASE("a plane stays a plane, its interior moves in the plane only, its boundary stays") {
    const PolygonMesh flat = grid(16, 0.3, 3);
    double uniformMoves = 0;
    for (int m = 0; m < 4; ++m) {
      SmoothOptions o = withMethod(m == 0 ? SmoothMethod::Laplacian : m == 1 ? SmoothMethod::Cotan : SmoothMethod::Taubin, 10);
      if (m == 3) o.weights = SmoothWeights::Cotan;
      CAPTURE(m);
      const PolygonMesh s = smooth(flat, o, "grid");
      size_t moved = 0;
      double moves = 0;
      for (size_t v = 0; v < s.positions.size(); ++v) {
        CHECK(s.positions[v].z == 0.0f);
        if (onGridBoundary(flat.positions[v])) CHECK(s.positions[v] == flat.positions[v]);
        else moved += s.positions[v] != flat.positions[v];
        moves += length(s.positions[v] - flat.positions[v]);
      }
      MESSAGE("method ", m, ": ", moved, " of 225 interior vertices moved, by ", moves, " in all");
      if (m == 0) uniformMoves = moves;
      if (m == 0 || m == 2) {
        CHECK(moved == 15 * 15);
      } else {
        // The cotangent Laplacian of a plane's coordinates is 0 (they are linear functions) but
        // where an edge's weight was clamped (here about half the diagonals, whose opposite
        // angles sum to about 180°): vertices move less than under the uniform one (measured:
        // 1.59 and 0.70 against 2.99 in all).
        CHECK(moves < 0.6 * uniformMoves);
      }
    }
    // Tilted by a rotation, it stays in its plane (to float rounding).
    PolygonMesh tilted = flat;
    const double c = std::cos(0.7), sn = std::sin(0.7);
    for (Vec3f& p : tilted.positions) p = {p.x, float(c * p.y - sn * p.z), float(sn * p.y + c * p.z)};
    const PolygonMesh s = smooth(tilted, withMethod(SmoothMethod::Cotan, 20), "grid");
    double farthest = 0;
    for (const Vec3f& p : s.positions) farthest = std::max(farthest, std::abs(-sn * p.y + c * p.z));
    CHECK(farthest < 1e-6);
  }

  TEST_CASE("with smooth_boundary, boundary vertices move along the boundary") {
    const PolygonMesh flat = grid(8, 0.3, 5);
    // Move the bottom side's vertices along it unevenly; a step spreads them along the line y = 0
    // (each toward the mean of its two neighbours on the side; the corners, whose boundary
    // neighbours are on two sides, move off it, so later steps round the corners off).
    PolygonMesh uneven = flat;
    for (int i = 1; i < 8; ++i) uneven.positions[size_t(i)].x = float(i * i) / 64.0f;
    SmoothOptions o = withMethod(SmoothMethod::Laplacian, 1);
    o.keepBoundary = false;
    const PolygonMesh s = smooth(uneven, o, "grid");
    for (int i = 1; i < 8; ++i) {
      CHECK(s.positions[size_t(i)].y == 0.0f);
      CHECK(s.positions[size_t(i)].x != uneven.positions[size_t(i)].x);
    }
    // Evenness improves: the largest gap between neighbours on the side shrinks.
    auto largestGap = [](const PolygonMesh& m) {
      float gap = 0;
      for (int i = 0; i < 8; ++i) gap = std::max(gap, m.positions[size_t(i + 1)].x - m.positions[size_t(i)].x);
      return gap;
    };
    CHECK(largestGap(uneven) == doctest::Approx(15.0 / 64));
    CHECK(largestGap(s) == doctest::Approx(13.0 / 64));  // between 6 and 7, each moved by 0.5/64
    // Kept (the default), they stay.
    const PolygonMesh kept = smooth(uneven, withMethod(SmoothMethod::Laplacian, 5), "grid");
    for (int i = 0; i <= 8; ++i) CHECK(kept.positions[size_t(i)] == uneven.positions[size_t(i)]);
  }

  TEST_CASE("a cube's corners and edges stay; its sides stay flat") {
    const PolygonMesh box = cube(6);
    auto onEdge = [](const Vec3f& p) {
      return int(std::abs(p.x) == 0.5f) + int(std::abs(p.y) == 0.5f) + int(std::abs(p.z) == 0.5f) >= 2;
    };
    for (SmoothMethod method : {SmoothMethod::Laplacian, SmoothMethod::Cotan, SmoothMethod::Taubin}) {
      CAPTURE(int(method));
      SmoothStats stats;
      const PolygonMesh s = smooth(box, withMethod(method, 10), "cube", &stats);
      CHECK(stats.fixedCrease == 8 + 12 * 5);  // corners and the edges' inner vertices
      CHECK(stats.fixedBoundary == 0);
      for (size_t v = 0; v < s.positions.size(); ++v) {
        const Vec3f& p = box.positions[v];
        if (onEdge(p)) {
          CHECK(s.positions[v] == p);
        } else {
          // On its side's plane: the coordinate that is ±½ stays.
          for (int axis = 0; axis < 3; ++axis)
            if (std::abs(p[axis]) == 0.5f) CHECK(std::abs(s.positions[v][axis] - p[axis]) < 1e-7f);
        }
      }
    }
    // Asked to smooth the creases, the corners move inward.
    SmoothOptions o = withMethod(SmoothMethod::Laplacian, 10);
    o.keepCreases = false;
    const PolygonMesh rounded = smooth(box, o, "cube");
    CHECK(length(rounded.positions[0]) < length(box.positions[0]) - 0.05f);
    // A crease angle above the cube's 90° keeps nothing.
    o.keepCreases = true;
    o.creaseAngle = 95;
    SmoothStats stats;
    smooth(box, o, "cube", &stats);
    CHECK(stats.fixedCrease == 0);
  }

  TEST_CASE("UVs, colours and faces are kept; normals and vertex attributes are dropped") {
    PolygonMesh m = grid(4, 0.3, 9);
    for (const Vec3f& p : m.positions) {
      m.uvs.values.push_back({p.x, p.y});
      m.colors.values.push_back({p.x, 0.5f, p.y});
      m.normals.values.push_back({0, 0, 1});
    }
    m.vertexAttributes.push_back({"height", 1, std::vector<float>(m.positions.size(), 1.0f)});
    const PolygonMesh s = smooth(m, {}, "grid");
    REQUIRE(s.uvs.values.size() == m.uvs.values.size());
    for (size_t i = 0; i < m.uvs.values.size(); ++i)
      CHECK((s.uvs.values[i].x == m.uvs.values[i].x && s.uvs.values[i].y == m.uvs.values[i].y));
    CHECK(s.colors.values == m.colors.values);
    CHECK(s.faceIndices == m.faceIndices);
    CHECK(s.normals.empty());
    CHECK(s.vertexAttributes.empty());
  }

  TEST_CASE("the result does not depend on the thread count") {
    PolygonMesh noisy = sphere(6, 1.0);
    addRadialNoise(noisy, 0.02, 13);
    SmoothOptions o;
    o.weights = SmoothWeights::Cotan;
    const PolygonMesh a = smooth(noisy, o, "sphere");
    PolygonMesh b;
    {
      const tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
      b = smooth(noisy, o, "sphere");
    }
    CHECK(a.positions == b.positions);
  }

  TEST_CASE("bad parameters are refused with their range") {
    CHECK(parseError(R"({"op": "smooth", "lambda": 0})").find("--lambda: value 0 is out of range; expected in (0, 1]") !=
          std::string::npos);
    CHECK(parseError(R"({"op": "smooth", "lambda": 1.5})").find("expected in (0, 1]") != std::string::npos);
    CHECK(parseError(R"({"op": "smooth", "iterations": 0})").find("--iterations: value 0 is out of range; expected 1 to 10000") !=
          std::string::npos);
    // Taubin: 0 < λ < −μ.
    CHECK(parseError(R"({"op": "smooth", "lambda": 0.5, "mu": -0.4})")
              .find("--mu: value -0.4 is out of range; expected mu ≥ -1 and below -lambda (-0.5") != std::string::npos);
    CHECK(parseError(R"({"op": "smooth", "mu": 0.2})").find("below -lambda") != std::string::npos);
    CHECK(parseError(R"({"op": "smooth", "mu": -1.5})").find("expected mu ≥ -1 and below -lambda") != std::string::npos);
    CHECK(parseError(R"({"op": "smooth", "lambda": 0.6307, "mu": -0.6732})") == "(accepted)");  // Taubin's k_PB 0.1
    CHECK(parseError(R"({"op": "smooth", "method": "laplacian", "mu": -0.6})").find("--mu: mu is taubin's") != std::string::npos);
    CHECK(parseError(R"({"op": "smooth", "method": "cotan", "weights": "uniform"})").find("--weights:") != std::string::npos);
    CHECK(parseError(R"({"op": "smooth", "method": "gauss"})").find("unknown smoothing method \"gauss\"") != std::string::npos);
    CHECK(parseError(R"({"op": "smooth", "smooth_creases": true, "crease_angle": 30})").find("--crease-angle:") !=
          std::string::npos);
    CHECK(parseError(R"({"op": "smooth", "crease_angle": 181})").find("expected 0 to 180") != std::string::npos);
    // The op itself, called directly.
    SmoothOptions o;
    o.lambda = 0;
    CHECK_THROWS_WITH_AS(smooth(grid(2, 0, 1), o, "grid"), doctest::Contains("lambda 0 is out of range; expected in (0, 1]"),
                         InputError);
    // Taubin's 0 < λ < −μ is the op's own rule too: a μ from −λ up is refused, with the parser's range.
    SmoothOptions taubin;
    taubin.lambda = 0.5f;
    for (const float mu : {-0.4f, -0.5f, 0.2f}) {
      taubin.mu = mu;
      CAPTURE(mu);
      const std::string expected =
          "mu " + OpOption::format(mu) + " is out of range; expected mu ≥ -1 and below -lambda (-0.5; Taubin: 0 < λ < −μ)";
      CHECK_THROWS_WITH_AS(smooth(grid(2, 0, 1), taubin, "grid"), doctest::Contains(expected.c_str()), InputError);
    }
    taubin.mu = -0.51f;
    CHECK_NOTHROW(smooth(grid(2, 0, 1), taubin, "grid"));
    // Cotangent weights need triangles.
    PolygonMesh quad;
    quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    quad.faceSizes = {4};
    quad.faceIndices = {0, 1, 2, 3};
    CHECK_THROWS_WITH_AS(smooth(quad, withMethod(SmoothMethod::Cotan, 1), "quad"),
                         doctest::Contains("cotangent weights need triangles; this face has 4 corners"), InputError);
    CHECK_NOTHROW(smooth(quad, withMethod(SmoothMethod::Laplacian, 1), "quad"));
  }

  TEST_CASE("the scene loader and geri mesh smooth refuse them too") {
    const std::string scene =
        R"({"objects": [{"name": "a", "shape": {"type": "box"}, "geometry": [{"op": "smooth", "lambda": 0.5, "mu": -0.3}]}]})";
    const std::string error = test::loadTextError(scene);
    CHECK(error.find("mu") != std::string::npos);
    CHECK(error.find("below -lambda") != std::string::npos);
    CHECK(test::loadTextError(R"({"objects": [{"name": "a", "shape": {"type": "box"}, "geometry": [{"op": "smooth", "iterations": 0}]}]})")
              .find("expected 1 to 10000") != std::string::npos);

    const test::ScratchDir dir;
    PolygonMesh noisy = sphere(2, 1.0);
    addRadialNoise(noisy, 0.05, 17);
    const std::string in = dir.path("in.ply"), out = dir.path("out.ply");
    writeMesh(noisy, in);
    std::string err;
    CHECK(runGeri(dir, "mesh smooth '" + in + "' '" + out + "' --lambda 0.5 --mu -0.4", &err) != 0);
    CHECK(err.find("--mu: value -0.4 is out of range; expected mu ≥ -1 and below -lambda") != std::string::npos);
    CHECK(runGeri(dir, "mesh smooth '" + in + "' '" + out + "' --iterations 0", &err) != 0);
    CHECK(err.find("--iterations: value 0 is out of range; expected 1 to 10000") != std::string::npos);
    // And runs the op as the library does.
    REQUIRE(runGeri(dir, "mesh smooth '" + in + "' '" + out + "' --method laplacian --iterations 3", &err) == 0);
    const PolygonMesh written = readMesh(out);
    const PolygonMesh expected = smooth(prepareMesh(noisy, "in"), withMethod(SmoothMethod::Laplacian, 3), "in");
    REQUIRE(written.positions.size() == expected.positions.size());
    CHECK(written.positions == expected.positions);
  }
}
