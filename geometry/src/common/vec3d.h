// Double-precision 3-vectors for the geometry stage's numerics (quadrics, curvature, distances),
// where Vec3f's 24 bits would floor the errors. Private to geri_geometry.
#pragma once

#include "geri/core/vec.h"

#include <cmath>

namespace geri::detail {

struct Vec3d {
  double x = 0, y = 0, z = 0;
  Vec3d() = default;
  Vec3d(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
  explicit Vec3d(const Vec3f& v) : x(v.x), y(v.y), z(v.z) {}
  Vec3d& operator+=(const Vec3d& b) { x += b.x; y += b.y; z += b.z; return *this; }
  Vec3d& operator-=(const Vec3d& b) { x -= b.x; y -= b.y; z -= b.z; return *this; }
};
inline Vec3d operator+(const Vec3d& a, const Vec3d& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3d operator-(const Vec3d& a, const Vec3d& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3d operator-(const Vec3d& a) { return {-a.x, -a.y, -a.z}; }
inline Vec3d operator*(const Vec3d& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline Vec3d operator*(double s, const Vec3d& a) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(const Vec3d& a, const Vec3d& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const Vec3d& a) { return std::sqrt(dot(a, a)); }
inline Vec3d lerp(const Vec3d& a, const Vec3d& b, double t) { return a * (1.0 - t) + b * t; }
// The unit vector along a, or the zero vector for a zero (or non-finite) a.
inline Vec3d normalizedOrZero(const Vec3d& a) {
  const double l = length(a);
  return l > 0 && std::isfinite(l) ? a * (1 / l) : Vec3d();
}
inline Vec3f toVec3f(const Vec3d& a) { return {float(a.x), float(a.y), float(a.z)}; }

}  // namespace geri::detail
