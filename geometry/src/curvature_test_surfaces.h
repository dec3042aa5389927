// Analytic surfaces with closed-form curvature, tessellated regularly, jittered or irregularly
// (jittered, then made Delaunay-like by edge flips), for the curvature tests and benchmark.
// Header-only and not part of the library: tests/geometry/test_curvature.cpp and
// bench/bench_curvature.cpp include it.
#pragma once

#include "curvature_internal.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <unordered_set>
#include <utility>
#include <vector>

namespace geri::curvature_test {

using curvature_detail::Vec3d;

enum class Surface { Sphere, Torus, Ellipsoid, Paraboloid };
enum class Layout { Regular, Jittered, Irregular };

inline const char* surfaceName(Surface s) {
  switch (s) {
    case Surface::Sphere: return "sphere";
    case Surface::Torus: return "torus";
    case Surface::Ellipsoid: return "ellipsoid";
    case Surface::Paraboloid: return "paraboloid";
  }
  return "?";
}
inline const char* layoutName(Layout l) {
  switch (l) {
    case Layout::Regular: return "regular";
    case Layout::Jittered: return "jittered";
    case Layout::Irregular: return "irregular";
  }
  return "?";
}

// The surfaces' dimensions: sphere of radius 1 at the origin; torus around z with R = 1,
// r = 0.4; ellipsoid with semi-axes (1, 0.7, 0.4); paraboloid z = (x² + y²)/2 over [−1, 1]².
constexpr double kTorusMajor = 1.0, kTorusMinor = 0.4;
constexpr double kEllipsoidAxes[3] = {1.0, 0.7, 0.4};

struct ExactCurvature {
  double k1 = 0, k2 = 0;  // k1 ≥ k2; positive where the surface bends away from its normal
  double mean() const { return 0.5 * (k1 + k2); }
  double gaussian() const { return k1 * k2; }
};

// Closed forms at a point on the surface, with the normal the tessellations face along: outward
// for the closed ones, +z for the paraboloid (which therefore has k1, k2 < 0).
inline ExactCurvature exactCurvature(Surface s, const Vec3d& p) {
  switch (s) {
    case Surface::Sphere: {
      const double k = 1 / curvature_detail::length(p);
      return {k, k};
    }
    case Surface::Torus: {
      // cos v from the distance to the axis; k along the tube 1/r, around the axis cos v/(R + r cos v).
      const double cosV = std::clamp((std::hypot(p.x, p.y) - kTorusMajor) / kTorusMinor, -1.0, 1.0);
      const double around = cosV / (kTorusMajor + kTorusMinor * cosV);
      return {std::max(1 / kTorusMinor, around), std::min(1 / kTorusMinor, around)};
    }
    case Surface::Ellipsoid: {
      const double a = kEllipsoidAxes[0], b = kEllipsoidAxes[1], c = kEllipsoidAxes[2];
      const double abc2 = a * a * b * b * c * c;
      const double q = std::sqrt(p.x * p.x / (a * a * a * a) + p.y * p.y / (b * b * b * b) + p.z * p.z / (c * c * c * c));
      const double gaussian = 1 / (abc2 * q * q * q * q);
      const double mean = (a * a + b * b + c * c - curvature_detail::dot(p, p)) / (2 * abc2 * q * q * q);
      const double root = std::sqrt(std::max(0.0, mean * mean - gaussian));
      return {mean + root, mean - root};
    }
    case Surface::Paraboloid: {
      const double w2 = 1 + p.x * p.x + p.y * p.y;
      return {-1 / (w2 * std::sqrt(w2)), -1 / std::sqrt(w2)};
    }
  }
  return {};
}

inline Vec3d exactNormal(Surface s, const Vec3d& p) {
  switch (s) {
    case Surface::Sphere: return curvature_detail::normalizedOrZero(p);
    case Surface::Torus: {
      const double rho = std::hypot(p.x, p.y);
      const Vec3d centre(p.x / rho * kTorusMajor, p.y / rho * kTorusMajor, 0);
      return curvature_detail::normalizedOrZero(p - centre);
    }
    case Surface::Ellipsoid: {
      const double a = kEllipsoidAxes[0], b = kEllipsoidAxes[1], c = kEllipsoidAxes[2];
      return curvature_detail::normalizedOrZero(Vec3d(p.x / (a * a), p.y / (b * b), p.z / (c * c)));
    }
    case Surface::Paraboloid: return curvature_detail::normalizedOrZero(Vec3d(-p.x, -p.y, 1));
  }
  return {};
}

// A point of the surface near p (the closest one for sphere and torus; radial in the unit
// sphere's coordinates for the ellipsoid; vertical for the paraboloid).
inline Vec3d projectOnto(Surface s, const Vec3d& p) {
  switch (s) {
    case Surface::Sphere: return curvature_detail::normalizedOrZero(p);
    case Surface::Torus: {
      const double rho = std::hypot(p.x, p.y);
      const Vec3d centre(p.x / rho * kTorusMajor, p.y / rho * kTorusMajor, 0);
      return centre + curvature_detail::normalizedOrZero(p - centre) * kTorusMinor;
    }
    case Surface::Ellipsoid: {
      const double a = kEllipsoidAxes[0], b = kEllipsoidAxes[1], c = kEllipsoidAxes[2];
      const Vec3d unit = curvature_detail::normalizedOrZero(Vec3d(p.x / a, p.y / b, p.z / c));
      return {unit.x * a, unit.y * b, unit.z * c};
    }
    case Surface::Paraboloid: return {p.x, p.y, 0.5 * (p.x * p.x + p.y * p.y)};
  }
  return p;
}

struct SurfaceMesh {
  Surface surface = Surface::Sphere;
  std::vector<Vec3f> positions;
  std::vector<uint32_t> triangles;
  std::vector<uint8_t> measured;  // 1 where errors are taken (away from the paraboloid's rim)
  std::vector<uint8_t> fixed;     // 1 on the paraboloid's rim, which jitter leaves alone
};

// Deterministic uniform numbers in [0, 1) (splitmix64), the same on every platform.
class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}
  double uniform() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return double(z >> 11) * (1.0 / 9007199254740992.0);
  }

 private:
  uint64_t state_;
};

// A rotation from a random unit quaternion.
inline void randomRotation(Random& random, double m[9]) {
  double q[4], n = 0;
  for (double& c : q) {
    c = 2 * random.uniform() - 1;
    n += c * c;
  }
  n = std::sqrt(n);
  const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                       2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                       2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  std::copy(r, r + 9, m);
}

// Symmetric A = Q·diag(σ, 1, 1/σ)·Qᵀ with Q a random rotation: det A = 1, spectral radius σ.
inline void equiAffine(Random& random, double sigma, double a[9]) {
  double q[9];
  randomRotation(random, q);
  const double d[3] = {sigma, 1, 1 / sigma};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      a[3 * i + j] = 0;
      for (int k = 0; k < 3; ++k) a[3 * i + j] += q[3 * i + k] * d[k] * q[3 * j + k];
    }
}

// a·p for a row-major 3×3 matrix a.
inline Vec3d apply(const double a[9], const Vec3d& p) {
  return {a[0] * p.x + a[1] * p.y + a[2] * p.z, a[3] * p.x + a[4] * p.y + a[5] * p.z,
          a[6] * p.x + a[7] * p.y + a[8] * p.z};
}

// The unit sphere from an icosahedron whose faces are each cut into frequency² triangles:
// 10·frequency² + 2 vertices, all of valence 6 but twelve of valence 5. Outward-facing.
inline void icosphere(int frequency, std::vector<Vec3d>& positions, std::vector<uint32_t>& triangles) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  const Vec3d corners[12] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                             {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  const uint32_t faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                                 {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  const int n = frequency;
  positions.assign(corners, corners + 12);
  // Points on an edge are made once, from its lower-numbered end, so faces share them exactly.
  std::map<std::tuple<uint32_t, uint32_t, int>, uint32_t> edgePoints;
  auto edgePoint = [&](uint32_t a, uint32_t b, int k) -> uint32_t {  // k steps from a towards b
    if (k == 0) return a;
    if (k == n) return b;
    if (a > b) {
      std::swap(a, b);
      k = n - k;
    }
    auto [it, inserted] = edgePoints.try_emplace({a, b, k}, uint32_t(positions.size()));
    if (inserted) positions.push_back(corners[a] + (corners[b] - corners[a]) * (double(k) / n));
    return it->second;
  };
  for (const auto& f : faces) {
    const uint32_t A = f[0], B = f[1], C = f[2];
    // Lattice point (i, j) = A + i/n (B − A) + j/n (C − A).
    std::vector<uint32_t> lattice(size_t(n + 1) * size_t(n + 1), 0);
    auto at = [&](int i, int j) -> uint32_t& { return lattice[size_t(i) * size_t(n + 1) + size_t(j)]; };
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        if (j == 0) at(i, j) = edgePoint(A, B, i);
        else if (i == 0) at(i, j) = edgePoint(A, C, j);
        else if (i + j == n) at(i, j) = edgePoint(B, C, j);
        else {
          at(i, j) = uint32_t(positions.size());
          positions.push_back(corners[A] + (corners[B] - corners[A]) * (double(i) / n) +
                              (corners[C] - corners[A]) * (double(j) / n));
        }
      }
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        triangles.insert(triangles.end(), {at(i, j), at(i + 1, j), at(i, j + 1)});
        if (i + j < n - 1) triangles.insert(triangles.end(), {at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
  }
  for (Vec3d& p : positions) p = curvature_detail::normalizedOrZero(p);
}

// Flips edges whose opposite angles sum to more than π (the Delaunay condition, on the surface
// approximated by its chords), keeping every valence ≥ 4 and no triangle folded over.
inline void delaunayFlips(std::vector<Vec3d>& positions, std::vector<uint32_t>& triangles, int maxPasses = 30) {
  using curvature_detail::cross;
  using curvature_detail::dot;
  using curvature_detail::length;
  const size_t faceCount = triangles.size() / 3;
  std::vector<int> valence(positions.size(), 0);
  for (size_t c = 0; c < triangles.size(); ++c) ++valence[triangles[c]];  // faces per vertex
  auto angle = [&](uint32_t at, uint32_t a, uint32_t b) {
    const Vec3d u = positions[a] - positions[at], v = positions[b] - positions[at];
    return std::atan2(length(cross(u, v)), dot(u, v));
  };
  auto key = [](uint32_t a, uint32_t b) { return (uint64_t(std::min(a, b)) << 32) | std::max(a, b); };
  struct Side {
    uint64_t key;
    uint32_t face, corner;
    bool operator<(const Side& o) const { return key != o.key ? key < o.key : face < o.face; }
  };
  std::vector<Side> sides(triangles.size());
  for (int pass = 0; pass < maxPasses; ++pass) {
    for (size_t f = 0; f < faceCount; ++f)
      for (uint32_t k = 0; k < 3; ++k)
        sides[3 * f + k] = {key(triangles[3 * f + k], triangles[3 * f + (k + 1) % 3]), uint32_t(f), k};
    std::sort(sides.begin(), sides.end());
    auto exists = [&](uint64_t k) {
      auto it = std::lower_bound(sides.begin(), sides.end(), Side{k, 0, 0});
      return it != sides.end() && it->key == k;
    };
    std::vector<uint8_t> touched(faceCount, 0);
    std::unordered_set<uint64_t> created;
    size_t flips = 0;
    for (size_t i = 0; i + 1 < sides.size(); ++i) {
      if (sides[i].key != sides[i + 1].key || (i + 2 < sides.size() && sides[i + 2].key == sides[i].key)) continue;
      const uint32_t f = sides[i].face, g = sides[i + 1].face;
      if (touched[f] || touched[g]) continue;
      const uint32_t a = triangles[3 * f + sides[i].corner], b = triangles[3 * f + (sides[i].corner + 1) % 3];
      const uint32_t c = triangles[3 * f + (sides[i].corner + 2) % 3];
      const uint32_t ga = triangles[3 * g + sides[i + 1].corner], gb = triangles[3 * g + (sides[i + 1].corner + 1) % 3];
      const uint32_t d = triangles[3 * g + (sides[i + 1].corner + 2) % 3];
      if (ga != b || gb != a || c == d) continue;  // inconsistent orientation or a folded pair
      if (angle(c, a, b) + angle(d, b, a) <= M_PI + 1e-9) continue;
      if (valence[a] <= 4 || valence[b] <= 4) continue;
      const uint64_t newKey = key(c, d);
      if (exists(newKey) || created.count(newKey)) continue;
      const Vec3d oldNormal = cross(positions[b] - positions[a], positions[c] - positions[a]) +
                              cross(positions[a] - positions[b], positions[d] - positions[b]);
      const Vec3d n1 = cross(positions[d] - positions[a], positions[c] - positions[a]);
      const Vec3d n2 = cross(positions[b] - positions[d], positions[c] - positions[d]);
      if (!(dot(n1, oldNormal) > 0) || !(dot(n2, oldNormal) > 0)) continue;
      triangles[3 * f] = a, triangles[3 * f + 1] = d, triangles[3 * f + 2] = c;
      triangles[3 * g] = d, triangles[3 * g + 1] = b, triangles[3 * g + 2] = c;
      touched[f] = touched[g] = 1;
      --valence[a], --valence[b], ++valence[c], ++valence[d];
      created.insert(newKey);
      ++flips;
    }
    if (flips == 0) break;
  }
}

// Moves each free vertex by a random tangent offset of up to `amount` times its shortest edge,
// then back onto the surface; offsets that would fold a triangle over are halved until none does.
inline void jitter(Surface s, std::vector<Vec3d>& positions, const std::vector<uint32_t>& triangles,
                   const std::vector<uint8_t>& fixed, double amount, uint64_t seed) {
  using curvature_detail::cross;
  using curvature_detail::dot;
  using curvature_detail::length;
  std::vector<double> shortest(positions.size(), 1e300);
  for (size_t t = 0; t < triangles.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = triangles[t + k], b = triangles[t + (k + 1) % 3];
      const double l = length(positions[a] - positions[b]);
      shortest[a] = std::min(shortest[a], l);
      shortest[b] = std::min(shortest[b], l);
    }
  Random random(seed);
  const std::vector<Vec3d> original = positions;
  std::vector<Vec3d> offset(positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    const double angle = 2 * M_PI * random.uniform(), radius = amount * shortest[v] * std::sqrt(random.uniform());
    if (fixed[v]) continue;
    const Vec3d n = exactNormal(s, positions[v]);
    const Vec3d t1 = curvature_detail::anyPerpendicular(n), t2 = cross(n, t1);
    offset[v] = (t1 * std::cos(angle) + t2 * std::sin(angle)) * radius;
  }
  std::vector<double> factor(positions.size(), 1.0);
  for (int round = 0; round < 20; ++round) {
    for (size_t v = 0; v < positions.size(); ++v)
      if (!fixed[v]) positions[v] = projectOnto(s, original[v] + offset[v] * factor[v]);
    bool folded = false;
    for (size_t t = 0; t < triangles.size(); t += 3) {
      const Vec3d& a = positions[triangles[t]];
      const Vec3d n = cross(positions[triangles[t + 1]] - a, positions[triangles[t + 2]] - a);
      const Vec3d centre = (a + positions[triangles[t + 1]] + positions[triangles[t + 2]]) * (1.0 / 3);
      if (dot(n, exactNormal(s, centre)) > 0.2 * length(n)) continue;
      folded = true;
      for (int k = 0; k < 3; ++k) factor[triangles[t + k]] *= 0.5;
    }
    if (!folded) break;
  }
}

// A tessellation of about `vertices` vertices (icospheres for sphere and ellipsoid, grids for
// torus and paraboloid). Jittered: offsets up to 0.25 of the shortest edge. Irregular: up to 0.45,
// then Delaunay flips, which leave valences from 4 to 8 or more.
inline SurfaceMesh makeSurfaceMesh(Surface s, Layout layout, int vertices, uint64_t seed = 1) {
  SurfaceMesh mesh;
  mesh.surface = s;
  std::vector<Vec3d> positions;
  std::vector<uint32_t>& triangles = mesh.triangles;
  if (s == Surface::Sphere || s == Surface::Ellipsoid) {
    const int frequency = std::max(1, int(std::lround(std::sqrt((vertices - 2) / 10.0))));
    icosphere(frequency, positions, triangles);
    if (s == Surface::Ellipsoid)
      for (Vec3d& p : positions) p = {p.x * kEllipsoidAxes[0], p.y * kEllipsoidAxes[1], p.z * kEllipsoidAxes[2]};
  } else if (s == Surface::Torus) {
    // Square cells at the tube's middle: around/along ≈ R/r.
    const int along = std::max(3, int(std::lround(std::sqrt(vertices * kTorusMinor / kTorusMajor))));
    const int around = std::max(3, int(std::lround(double(vertices) / along)));
    for (int i = 0; i < around; ++i)
      for (int j = 0; j < along; ++j) {
        const double u = 2 * M_PI * i / around, v = 2 * M_PI * j / along;
        const double rho = kTorusMajor + kTorusMinor * std::cos(v);
        positions.push_back({rho * std::cos(u), rho * std::sin(u), kTorusMinor * std::sin(v)});
      }
    auto at = [&](int i, int j) { return uint32_t((i % around) * along + j % along); };
    for (int i = 0; i < around; ++i)
      for (int j = 0; j < along; ++j)
        triangles.insert(triangles.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1)});
  } else {
    const int side = std::max(2, int(std::lround(std::sqrt(double(vertices)))));
    for (int i = 0; i < side; ++i)
      for (int j = 0; j < side; ++j) {
        const double x = -1 + 2.0 * j / (side - 1), y = -1 + 2.0 * i / (side - 1);
        positions.push_back(projectOnto(s, {x, y, 0}));
      }
    auto at = [&](int i, int j) { return uint32_t(i * side + j); };
    for (int i = 0; i + 1 < side; ++i)
      for (int j = 0; j + 1 < side; ++j)
        triangles.insert(triangles.end(), {at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i + 1, j)});
  }
  mesh.fixed.assign(positions.size(), 0);
  if (s == Surface::Paraboloid)
    for (size_t v = 0; v < positions.size(); ++v)
      mesh.fixed[v] = std::max(std::abs(positions[v].x), std::abs(positions[v].y)) > 1 - 1e-9 ? 1 : 0;
  if (layout == Layout::Jittered) jitter(s, positions, triangles, mesh.fixed, 0.25, seed);
  if (layout == Layout::Irregular) {
    jitter(s, positions, triangles, mesh.fixed, 0.45, seed);
    delaunayFlips(positions, triangles);
  }
  mesh.positions.resize(positions.size());
  mesh.measured.assign(positions.size(), 1);
  for (size_t v = 0; v < positions.size(); ++v) {
    mesh.positions[v] = curvature_detail::toVec3f(positions[v]);
    if (s == Surface::Paraboloid)
      mesh.measured[v] = std::max(std::abs(positions[v].x), std::abs(positions[v].y)) <= 0.75 ? 1 : 0;
  }
  return mesh;
}

inline ExactCurvature exactAt(const SurfaceMesh& mesh, size_t v) {
  return exactCurvature(mesh.surface, Vec3d(mesh.positions[v]));
}

// |est − exact| / max(|exact|, 0.1): relative where the curvature is large, absolute (in units
// of 0.1 per length) where it nearly vanishes.
inline double relativeError(double estimate, double exact) {
  return std::abs(estimate - exact) / std::max(std::abs(exact), 0.1);
}

}  // namespace geri::curvature_test
