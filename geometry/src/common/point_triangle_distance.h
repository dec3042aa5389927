// The exact distance from a point to a triangle: the nearest point of the triangle, with its
// barycentric coordinates and the feature (vertex, edge or face) it lies on. Shared by the
// triangle BVH (spatial/), surface comparison and reconstruction. Header-only so the BVH's leaf
// loop inlines it, as it did when both lived in one source file.
#pragma once

#include "common/vec3d.h"

#include <algorithm>
#include <cmath>

namespace geri::detail {

// Which feature of the triangle the closest point lies on (Ericson's Voronoi regions).
enum class TriangleRegion { VertexA, VertexB, VertexC, EdgeAB, EdgeBC, EdgeCA, Face };

struct TrianglePoint {
  Vec3d point;
  double u = 1, v = 0, w = 0;  // barycentric: point = u·a + v·b + w·c
  TriangleRegion region = TriangleRegion::VertexA;
};

namespace point_triangle_detail {

inline TrianglePoint at(const Vec3d& a, const Vec3d& b, const Vec3d& c, double u, double v, double w, TriangleRegion r) {
  TrianglePoint t;
  t.point = a * u + b * v + c * w;
  t.u = u, t.v = v, t.w = w;
  t.region = r;
  return t;
}

// t·(b − a) + a as barycentrics of the edge, t clamped to [0, 1]; a zero-length edge gives a.
inline double segmentParameter(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double l2 = dot(ab, ab);
  return l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
}

}  // namespace point_triangle_detail

// The point of triangle abc nearest to p, by Ericson's region tests (Real-Time Collision
// Detection, 2005, §5.1.5). Degenerate triangles give a point of their segment or vertex.
inline TrianglePoint closestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  using point_triangle_detail::at;
  using point_triangle_detail::segmentParameter;
  const Vec3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return at(a, b, c, 1, 0, 0, TriangleRegion::VertexA);

  const Vec3d bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return at(a, b, c, 0, 1, 0, TriangleRegion::VertexB);

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 - d3 > 0 ? d1 / (d1 - d3) : 0.0;
    return at(a, b, c, 1 - v, v, 0, TriangleRegion::EdgeAB);
  }

  const Vec3d cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return at(a, b, c, 0, 0, 1, TriangleRegion::VertexC);

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 - d6 > 0 ? d2 / (d2 - d6) : 0.0;
    return at(a, b, c, 1 - w, 0, w, TriangleRegion::EdgeCA);
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    const double w = den > 0 ? (d4 - d3) / den : 0.0;
    return at(a, b, c, 0, 1 - w, w, TriangleRegion::EdgeBC);
  }

  const double sum = va + vb + vc;
  if (!(sum > 0)) {
    // Collinear corners reaching the face case through rounding: the nearest of the three edges.
    const double tab = segmentParameter(p, a, b), tbc = segmentParameter(p, b, c), tca = segmentParameter(p, c, a);
    const TrianglePoint e[3] = {at(a, b, c, 1 - tab, tab, 0, TriangleRegion::EdgeAB),
                                at(a, b, c, 0, 1 - tbc, tbc, TriangleRegion::EdgeBC),
                                at(a, b, c, tca, 0, 1 - tca, TriangleRegion::EdgeCA)};
    int best = 0;
    double bestD2 = INFINITY;
    for (int i = 0; i < 3; ++i) {
      const Vec3d d = p - e[i].point;
      if (dot(d, d) < bestD2) bestD2 = dot(d, d), best = i;
    }
    return e[best];
  }
  const double v = vb / sum, w = vc / sum;
  return at(a, b, c, 1 - v - w, v, w, TriangleRegion::Face);
}

}  // namespace geri::detail
