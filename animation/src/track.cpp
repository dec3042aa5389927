#include "geri/animation/track.h"

#include <algorithm>
#include <cmath>

namespace geri {

namespace {

template <int N>
using V = std::array<double, N>;

template <int N>
V<N> combine(double a, const V<N>& x, double b, const V<N>& y) {
  V<N> r;
  for (int i = 0; i < N; ++i) r[i] = a * x[i] + b * y[i];
  return r;
}

// The cubic Hermite segment from (p0, m0) to (p1, m1) over duration h at s ∈ [0, 1].
template <int N>
V<N> hermite(const V<N>& p0, const V<N>& m0, const V<N>& p1, const V<N>& m1, double h, double s) {
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  V<N> r;
  for (int i = 0; i < N; ++i) r[i] = h00 * p0[i] + h10 * h * m0[i] + h01 * p1[i] + h11 * h * m1[i];
  return r;
}

// The Bézier parameter at which x(s) = t for control abscissae x0 ≤ x1, x2 ≤ x3 (monotone once
// the handles are kept inside the segment): Newton steps safeguarded by bisection.
double bezierParameter(double x0, double x1, double x2, double x3, double t) {
  auto x = [&](double s) {
    const double u = 1 - s;
    return u * u * u * x0 + 3 * u * u * s * x1 + 3 * u * s * s * x2 + s * s * s * x3;
  };
  auto dx = [&](double s) {
    const double u = 1 - s;
    return 3 * u * u * (x1 - x0) + 6 * u * s * (x2 - x1) + 3 * s * s * (x3 - x2);
  };
  double lo = 0, hi = 1, s = (t - x0) / (x3 - x0);
  for (int it = 0; it < 60; ++it) {
    const double f = x(s) - t;
    if (std::fabs(f) < 1e-14 * std::max(1.0, std::fabs(x3 - x0))) break;
    (f < 0 ? lo : hi) = s;
    const double d = dx(s);
    double next = d > 0 ? s - f / d : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    s = next;
  }
  return s;
}

}  // namespace

template <int N>
std::array<double, N> Track<N>::evaluate(double t) const {
  const size_t n = keys.size();
  if (n == 1) return keys[0].value;
  const double first = keys.front().time, last = keys.back().time;
  if (extrapolation == Extrapolation::Cycle && last > first) {
    const double span = last - first;
    t = first + (t - first) - span * std::floor((t - first) / span);
  }
  if (interpolation != Interpolation::BSpline) {
    if (t <= first) return keys.front().value;
    if (t >= last) return keys.back().value;
  } else {
    t = std::clamp(t, first, last);
  }
  // Segment i: keys[i].time ≤ t < keys[i + 1].time.
  size_t i = size_t(std::upper_bound(keys.begin(), keys.end(), t,
                                     [](double x, const Keyframe<N>& k) { return x < k.time; }) -
                    keys.begin());
  i = std::min(n - 2, i == 0 ? 0 : i - 1);
  const Keyframe<N>& a = keys[i];
  const Keyframe<N>& b = keys[i + 1];
  const double h = b.time - a.time, s = (t - a.time) / h;
  switch (interpolation) {
    case Interpolation::Step:
      return t < b.time ? a.value : b.value;
    case Interpolation::Linear:
      return combine<N>(1 - s, a.value, s, b.value);
    case Interpolation::CatmullRom: {
      auto tangent = [&](size_t k) {
        const size_t lo = k == 0 ? 0 : k - 1, hi = std::min(n - 1, k + 1);
        return combine<N>(1 / (keys[hi].time - keys[lo].time), keys[hi].value, -1 / (keys[hi].time - keys[lo].time),
                          keys[lo].value);
      };
      return hermite<N>(a.value, tangent(i), b.value, tangent(i + 1), h, s);
    }
    case Interpolation::Hermite:
      return hermite<N>(a.value, a.outTangent, b.value, b.inTangent, h, s);
    case Interpolation::Bezier: {
      const double x1 = a.time + std::clamp(a.outTime, 0.0, h), x2 = b.time + std::clamp(b.inTime, -h, 0.0);
      const double u = bezierParameter(a.time, x1, x2, b.time, t), w = 1 - u;
      V<N> r;
      for (int c = 0; c < N; ++c) {
        const double y1 = a.value[c] + a.outTangent[c], y2 = b.value[c] + b.inTangent[c];
        r[c] = w * w * w * a.value[c] + 3 * w * w * u * y1 + 3 * w * u * u * y2 + u * u * u * b.value[c];
      }
      return r;
    }
    case Interpolation::BSpline: {
      auto control = [&](long k) { return keys[size_t(std::clamp<long>(k, 0, long(n) - 1))].value; };
      const V<N> p0 = control(long(i) - 1), p1 = control(long(i)), p2 = control(long(i) + 1), p3 = control(long(i) + 2);
      const double s2 = s * s, s3 = s2 * s;
      const double b0 = (1 - s) * (1 - s) * (1 - s) / 6, b1 = (3 * s3 - 6 * s2 + 4) / 6,
                   b2 = (-3 * s3 + 3 * s2 + 3 * s + 1) / 6, b3 = s3 / 6;
      V<N> r;
      for (int c = 0; c < N; ++c) r[c] = b0 * p0[c] + b1 * p1[c] + b2 * p2[c] + b3 * p3[c];
      return r;
    }
  }
  return a.value;
}

template struct Track<1>;
template struct Track<3>;
template struct Track<4>;

}  // namespace geri
