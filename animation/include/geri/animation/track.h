// Keyframe tracks: a value of N components as a function of time, by the interpolations
// animation packages offer.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace geri {

enum class Interpolation {
  Step,        // the earlier key's value
  Linear,
  CatmullRom,  // cubic Hermite with tangents (v_{i+1} − v_{i−1})/(t_{i+1} − t_{i−1}) (one-sided at the ends)
  Hermite,     // cubic Hermite with each key's explicit in/out tangents (value per second)
  Bezier,      // cubic Bézier per segment with in/out handles in time and value, as curve editors use
  BSpline,     // uniform cubic B-spline with the keys as control points (approximating; ends clamped)
};

// Before the first and after the last key: hold the end value, or repeat the keys' span.
enum class Extrapolation { Hold, Cycle };

template <int N>
struct Keyframe {
  double time = 0;
  std::array<double, N> value{};
  // Hermite: derivatives arriving at and leaving the key. Bezier: the handles' value offsets
  // from the key, at time offsets inTime (≤ 0) and outTime (≥ 0).
  std::array<double, N> inTangent{}, outTangent{};
  double inTime = 0, outTime = 0;
};

template <int N>
struct Track {
  Interpolation interpolation = Interpolation::Linear;
  Extrapolation extrapolation = Extrapolation::Hold;
  std::vector<Keyframe<N>> keys;  // strictly increasing times

  // The value at time t; keys must be non-empty.
  std::array<double, N> evaluate(double t) const;
};

extern template struct Track<1>;
extern template struct Track<3>;
extern template struct Track<4>;  // quaternion components, for glTF's cubic-spline rotations

}  // namespace geri
