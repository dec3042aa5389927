// Physically planned motion, after Witkin & Kass 1988, "Spacetime constraints": the trajectory
// of a point mass m from `from` at t0 to `to` at t1, at rest at both ends, that spends the least
// jet fuel ∫|f|² dt under m·x'' − f − m·g = 0. With x at `steps` + 1 equally spaced times and
// x'' by central differences, f is linear in x and the problem is a linear least-squares one,
// solved per axis (Eigen).
#pragma once

#include <array>
#include <vector>

namespace geri {

struct SpacetimeProblem {
  std::array<double, 3> from{}, to{};
  double t0 = 0, t1 = 1;
  double mass = 1;
  std::array<double, 3> gravity{0, -9.81, 0};
  int steps = 100;  // 4 .. 4096
};

struct SpacetimeMotion {
  std::vector<double> times;                    // steps + 1
  std::vector<std::array<double, 3>> positions;  // steps + 1, from … to
  std::vector<std::array<double, 3>> forces;     // steps + 1 (at the ends from the rest conditions)
  double fuel = 0;                               // ∫|f|² dt by the trapezoid rule
};

// Throws InputError (element "animation") for t1 ≤ t0, mass ≤ 0 or steps out of range.
SpacetimeMotion planSpacetimeMotion(const SpacetimeProblem& problem);

}  // namespace geri
