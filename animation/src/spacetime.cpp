#include "geri/animation/spacetime.h"

#include "geri/core/error.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <string>

namespace geri {

SpacetimeMotion planSpacetimeMotion(const SpacetimeProblem& p) {
  const SourceLocation where{"", 0, 0, "animation"};
  if (!(p.t1 > p.t0)) throw InputError(where, "spacetime: t1 must be after t0");
  if (!(p.mass > 0)) throw InputError(where, "spacetime: mass must be > 0");
  if (p.steps < 4 || p.steps > 4096)
    throw InputError(where, "spacetime: steps must be 4 to 4096, not " + std::to_string(p.steps));
  const int n = p.steps;
  const double h = (p.t1 - p.t0) / n;
  // Unknowns x_1 … x_{n−1}; x_0 = from and x_n = to. Rest at the ends by central differences
  // with mirrored ghost points (x_{−1} = x_1, x_{n+1} = x_{n−1}), which keeps the scheme second
  // order. Rows k = 0 … n: f_k/m = (x_{k+1} − 2x_k + x_{k−1})/h² − g, weighted by the trapezoid
  // rule's √w_k (½ at the ends) so that the least-squares sum is ∫|f|² dt.
  const int unknowns = n - 1, rows = n + 1;
  auto weight = [&](int k) { return k == 0 || k == n ? std::sqrt(0.5) : 1.0; };
  // The second difference at row k as coefficients of x_{k−1}, x_k, x_{k+1} (ghosts folded in).
  auto coefficient = [&](int k, int d) {
    if (d == 0) return -2.0;
    if ((k == 0 && d == 1) || (k == n && d == -1)) return 2.0;
    if ((k == 0 && d == -1) || (k == n && d == 1)) return 0.0;
    return 1.0;
  };
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, unknowns);
  SpacetimeMotion motion;
  motion.times.resize(size_t(n) + 1);
  for (int k = 0; k <= n; ++k) motion.times[size_t(k)] = p.t0 + k * h;
  motion.positions.assign(size_t(n) + 1, {});
  for (int k = 0; k <= n; ++k)
    for (int d = -1; d <= 1; ++d) {
      const int j = k + d;
      if (j >= 1 && j <= n - 1) a(k, j - 1) += weight(k) * coefficient(k, d);
    }
  const Eigen::LDLT<Eigen::MatrixXd> normal((a.transpose() * a).eval());
  for (int axis = 0; axis < 3; ++axis) {
    const double from = p.from[size_t(axis)], to = p.to[size_t(axis)];
    Eigen::VectorXd b(rows);
    for (int k = 0; k <= n; ++k) {
      double known = 0;  // the fixed end positions' share of the second difference
      for (int d = -1; d <= 1; ++d) {
        const int j = k + d;
        if (j == 0) known += coefficient(k, d) * from;
        if (j == n) known += coefficient(k, d) * to;
      }
      b(k) = weight(k) * (p.gravity[size_t(axis)] * h * h - known);
    }
    const Eigen::VectorXd x = normal.solve(a.transpose() * b);
    for (int k = 0; k <= n; ++k)
      motion.positions[size_t(k)][size_t(axis)] = k == 0 ? from : k == n ? to : x(k - 1);
  }
  motion.forces.assign(size_t(n) + 1, {});
  for (int k = 0; k <= n; ++k)
    for (int axis = 0; axis < 3; ++axis) {
      auto x = [&](int j) { return motion.positions[size_t(std::clamp(j, 0, n))][size_t(axis)]; };
      const double secondDifference = coefficient(k, -1) * x(k - 1) - 2 * x(k) + coefficient(k, 1) * x(k + 1);
      const double f = p.mass * (secondDifference / (h * h) - p.gravity[size_t(axis)]);
      motion.forces[size_t(k)][size_t(axis)] = f;
      motion.fuel += f * f * h * (k == 0 || k == n ? 0.5 : 1.0);
    }
  return motion;
}

}  // namespace geri
