#include "geri/animation/path.h"

#include "geri/core/cubic_basis.h"

#include "geri/core/error.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace geri {

namespace {

Point3 add(const Point3& a, const Point3& b, double s = 1) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }
Point3 scale(const Point3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot3(const Point3& a, const Point3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Point3 cross3(const Point3& a, const Point3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm3(const Point3& a) { return std::sqrt(dot3(a, a)); }
Point3 unit(const Point3& a) {
  const double n = norm3(a);
  return n > 0 ? scale(a, 1 / n) : Point3{0, 0, 0};
}

// 8-point Gauss–Legendre on [0, 1].
constexpr double kNodes[8] = {0.0198550717512319, 0.1016667612931866, 0.2372337950418355, 0.4082826787521751,
                              0.5917173212478249, 0.7627662049581645, 0.8983332387068134, 0.9801449282487681};
constexpr double kWeights[8] = {0.0506142681451881, 0.1111905172266872, 0.1568533229389436, 0.1813418916891810,
                                0.1813418916891810, 0.1568533229389436, 0.1111905172266872, 0.0506142681451881};

}  // namespace

CubicPath::CubicPath(PathKind kind, std::vector<Point3> c) {
  const SourceLocation where{"", 0, 0, "path"};
  if (kind == PathKind::Bezier) {
    if (c.size() < 4 || (c.size() - 1) % 3 != 0)
      throw InputError(where, "a bezier path needs 3n + 1 control points (4, 7, 10, ...), not " + std::to_string(c.size()));
    for (size_t i = 0; i + 3 < c.size(); i += 3) segments_.push_back({{c[i], c[i + 1], c[i + 2], c[i + 3]}});
  } else {
    if (c.size() < 4) throw InputError(where, "a bspline path needs at least 4 control points, not " + std::to_string(c.size()));
    const std::vector<Point3> bezier = toBezierControls<3>(CubicBasis::BSpline, c);
    for (size_t i = 0; i + 3 < bezier.size(); i += 3)
      segments_.push_back({{bezier[i], bezier[i + 1], bezier[i + 2], bezier[i + 3]}});
  }
  cumulative_.push_back(0);
  for (size_t i = 0; i < segments_.size(); ++i) cumulative_.push_back(cumulative_.back() + segmentLength(i, 1));
}

Point3 CubicPath::point(size_t i, double u) const {
  const Segment& s = segments_[i];
  const double w = 1 - u;
  Point3 r{};
  for (int k = 0; k < 3; ++k)
    r[k] = w * w * w * s.p[0][k] + 3 * w * w * u * s.p[1][k] + 3 * w * u * u * s.p[2][k] + u * u * u * s.p[3][k];
  return r;
}

Point3 CubicPath::derivative(size_t i, double u, int order) const {
  const Segment& s = segments_[i];
  const double w = 1 - u;
  Point3 r{};
  for (int k = 0; k < 3; ++k) {
    const double d0 = s.p[1][k] - s.p[0][k], d1 = s.p[2][k] - s.p[1][k], d2 = s.p[3][k] - s.p[2][k];
    r[k] = order == 1 ? 3 * (w * w * d0 + 2 * w * u * d1 + u * u * d2) : 6 * (w * (d1 - d0) + u * (d2 - d1));
  }
  return r;
}

double CubicPath::segmentLength(size_t i, double u) const {
  double sum = 0;
  for (int k = 0; k < 8; ++k) sum += kWeights[k] * norm3(derivative(i, u * kNodes[k], 1));
  return sum * u;
}

void CubicPath::locate(double distance, size_t& i, double& u) const {
  distance = std::clamp(distance, 0.0, length());
  i = size_t(std::upper_bound(cumulative_.begin(), cumulative_.end(), distance) - cumulative_.begin());
  i = std::min(segments_.size() - 1, i == 0 ? 0 : i - 1);
  const double within = distance - cumulative_[i], total = cumulative_[i + 1] - cumulative_[i];
  if (!(total > 0)) {
    u = 0;
    return;
  }
  // Newton on L(u) = within, safeguarded by bisection (L is increasing).
  double lo = 0, hi = 1;
  u = within / total;
  for (int it = 0; it < 50; ++it) {
    const double f = segmentLength(i, u) - within;
    if (std::fabs(f) < 1e-13 * std::max(1.0, total)) break;
    (f < 0 ? lo : hi) = u;
    const double speed = norm3(derivative(i, u, 1));
    double next = speed > 0 ? u - f / speed : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    u = next;
  }
}

Point3 CubicPath::positionAt(double distance) const {
  size_t i;
  double u;
  locate(distance, i, u);
  return point(i, u);
}

PathFrame CubicPath::frameAt(double distance) const {
  size_t i;
  double u;
  locate(distance, i, u);
  PathFrame f;
  f.position = point(i, u);
  const Point3 d1 = derivative(i, u, 1), d2 = derivative(i, u, 2);
  f.tangent = unit(d1);
  // The normal: the part of x'' across the tangent, unless the curve is (nearly) straight here.
  Point3 across = add(d2, f.tangent, -dot3(d2, f.tangent));
  if (norm3(across) > 1e-9 * std::max(1.0, dot3(d1, d1))) {
    f.normal = unit(across);
  } else {
    // Straight here: carry the normal of the nearest curved point before, by sampling back.
    Point3 previous{0, 0, 0};
    for (double back = distance; back > 0 && norm3(previous) == 0; back -= length() / 256) {
      size_t j;
      double v;
      locate(back, j, v);
      const Point3 t = unit(derivative(j, v, 1)), a = derivative(j, v, 2);
      const Point3 n = add(a, t, -dot3(a, t));
      if (norm3(n) > 1e-9 * std::max(1.0, dot3(derivative(j, v, 1), derivative(j, v, 1)))) previous = unit(n);
    }
    if (norm3(previous) == 0) {  // nowhere curved before: any perpendicular (largest-axis branch)
      const Point3 axis = std::fabs(f.tangent[0]) < 0.9 ? Point3{1, 0, 0} : Point3{0, 1, 0};
      previous = cross3(f.tangent, axis);
    }
    f.normal = unit(add(previous, f.tangent, -dot3(previous, f.tangent)));
  }
  f.binormal = cross3(f.tangent, f.normal);
  return f;
}

}  // namespace geri
