// Piecewise cubic curves in the four usual bases, brought to one: Bézier segments. Paths
// (path.h) and curve shapes evaluate, measure and render the Bézier form, so a curve given in any
// basis is the same curve everywhere.
#pragma once

#include "geri/core/error.h"

#include <array>
#include <string>
#include <vector>

namespace geri {

enum class CubicBasis {
  Bezier,      // 3n + 1 points: segments (p0..p3), (p3..p6), …; interpolates every third point
  BSpline,     // uniform cubic B-spline, n ≥ 4 points, n − 3 segments; approximates them
  CatmullRom,  // n ≥ 4 points, n − 3 segments between p1 … p(n−2), through each of those
  Hermite,     // n ≥ 2 points with a tangent (derivative per segment) at each, n − 1 segments
};

// The curve as Bézier control points (3 per segment, plus one), per component — positions, or
// positions with a radius as a fourth. Conversions (each segment's control points by its basis
// matrix against the Bézier one): B-spline a b c d → ((a + 4b + c)/6, (2b + c)/3, (b + 2c)/3,
// (b + 4c + d)/6) (Böhm 1980); Catmull-Rom a b c d → (b, b + (c − a)/6, c − (d − b)/6, c);
// Hermite (p, m), (q, n) → (p, p + m/3, q − n/3, q). Throws InputError (element `what`) for a
// wrong number of points or tangents.
template <size_t N>
std::vector<std::array<double, N>> toBezierControls(CubicBasis basis, const std::vector<std::array<double, N>>& c,
                                                     const std::vector<std::array<double, N>>& tangents = {},
                                                     const std::string& what = "points") {
  using P = std::array<double, N>;
  const SourceLocation where{"", 0, 0, what};
  auto mix = [](double wa, const P& a, double wb, const P& b, double wc, const P& cc, double wd, const P& d) {
    P r;
    for (size_t k = 0; k < N; ++k) r[k] = wa * a[k] + wb * b[k] + wc * cc[k] + wd * d[k];
    return r;
  };
  std::vector<P> out;
  switch (basis) {
    case CubicBasis::Bezier:
      if (c.size() < 4 || (c.size() - 1) % 3 != 0)
        throw InputError(where, "a bezier curve needs 3n + 1 control points (4, 7, 10, ...), not " + std::to_string(c.size()));
      return c;
    case CubicBasis::BSpline:
    case CubicBasis::CatmullRom:
      if (c.size() < 4)
        throw InputError(where, std::string("a ") + (basis == CubicBasis::BSpline ? "bspline" : "catmull-rom") +
                                    " curve needs at least 4 control points, not " + std::to_string(c.size()));
      for (size_t i = 0; i + 3 < c.size(); ++i) {
        const P &a = c[i], &b = c[i + 1], &cc = c[i + 2], &d = c[i + 3];
        if (basis == CubicBasis::BSpline) {
          if (out.empty()) out.push_back(mix(1.0 / 6, a, 4.0 / 6, b, 1.0 / 6, cc, 0, d));
          out.push_back(mix(0, a, 2.0 / 3, b, 1.0 / 3, cc, 0, d));
          out.push_back(mix(0, a, 1.0 / 3, b, 2.0 / 3, cc, 0, d));
          out.push_back(mix(0, a, 1.0 / 6, b, 4.0 / 6, cc, 1.0 / 6, d));
        } else {
          if (out.empty()) out.push_back(b);
          out.push_back(mix(-1.0 / 6, a, 1, b, 1.0 / 6, cc, 0, d));
          out.push_back(mix(0, a, 1.0 / 6, b, 1, cc, -1.0 / 6, d));
          out.push_back(cc);
        }
      }
      return out;
    case CubicBasis::Hermite:
      if (c.size() < 2) throw InputError(where, "a hermite curve needs at least 2 points, not " + std::to_string(c.size()));
      if (tangents.size() != c.size())
        throw InputError(where, "a hermite curve needs one tangent per point: " + std::to_string(c.size()) + " points, " +
                                    std::to_string(tangents.size()) + " tangents");
      for (size_t i = 0; i + 1 < c.size(); ++i) {
        if (out.empty()) out.push_back(c[i]);
        out.push_back(mix(1, c[i], 1.0 / 3, tangents[i], 0, c[i], 0, c[i]));
        out.push_back(mix(1, c[i + 1], -1.0 / 3, tangents[i + 1], 0, c[i], 0, c[i]));
        out.push_back(c[i + 1]);
      }
      return out;
  }
  return out;
}

}  // namespace geri
