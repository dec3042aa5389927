// Private to the renderer: deterministic sample positions keyed by (seed, pixel, sample).
#pragma once

#include "geri/core/vec.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace geri::detail {

// A 64-bit mix of several keys into one seed (the splitmix64 finaliser).
inline uint64_t mixBits(uint64_t v) {
  v ^= v >> 30;
  v *= 0xbf58476d1ce4e5b9ull;
  v ^= v >> 27;
  v *= 0x94d049bb133111ebull;
  v ^= v >> 31;
  return v;
}

inline uint32_t pixelPatternKey(uint64_t seed, uint32_t x, uint32_t y) {
  return uint32_t(mixBits(mixBits(seed + 0x9e3779b97f4a7c15ull) ^ (uint64_t(y) << 32 | x)));
}

// x / d and x mod d for a divisor fixed per sample grid, exact for every 32-bit x (Lemire, Kaser,
// Kurz 2019, "Faster remainder by direct computation"): a hardware division costs tens of
// cycles, and each sample took four of them.
struct FastDivisor {
  uint32_t d;
  uint64_t m;     // ⌊(2^64 − 1) / d⌋ + 1 (0 for d = 1, where x mod d is 0 and x / d is x)
  uint32_t mask;  // the smallest 2^k − 1 ≥ d − 1: the range permuteIndex() hashes over
  explicit FastDivisor(uint32_t divisor) : d(divisor), m(~uint64_t(0) / divisor + 1) {
    mask = d - 1;
    mask |= mask >> 1;
    mask |= mask >> 2;
    mask |= mask >> 4;
    mask |= mask >> 8;
    mask |= mask >> 16;
  }
  uint32_t mod(uint32_t x) const { return uint32_t((__uint128_t(m * x) * d) >> 64); }
  uint32_t div(uint32_t x) const { return d == 1 ? x : uint32_t((__uint128_t(m) * x) >> 64); }
};

// Correlated multi-jittered sampling (Kensler 2013, "Correlated Multi-Jittered Sampling",
// Pixar technical memo 13-01): N samples stratified on an m x n grid and in both 1D
// projections, for any N; `pattern` picks one of 2^32 independent patterns.
inline uint32_t permuteIndex(uint32_t i, const FastDivisor& count, uint32_t pattern) {
  const uint32_t mask = count.mask;
  // A bijective hash on [0, mask], cycled until it lands inside [0, count).
  do {
    i ^= pattern;
    i *= 0xe170893d;
    i ^= pattern >> 16;
    i ^= (i & mask) >> 4;
    i ^= pattern >> 8;
    i *= 0x0929eb3f;
    i ^= pattern >> 23;
    i ^= (i & mask) >> 1;
    i *= 1 | pattern >> 27;
    i *= 0x6935fa69;
    i ^= (i & mask) >> 11;
    i *= 0x74dcb303;
    i ^= (i & mask) >> 2;
    i *= 0x9e501cc3;
    i ^= (i & mask) >> 2;
    i *= 0xc860a3df;
    i &= mask;
    i ^= i >> 5;
  } while (i >= count.d);
  return count.mod(i + pattern);
}

inline float hashToUnitFloat(uint32_t i, uint32_t pattern) {
  i ^= pattern;
  i ^= i >> 17;
  i ^= i >> 10;
  i *= 0xb36534e5;
  i ^= i >> 12;
  i ^= i >> 21;
  i *= 0x93fc4795;
  i ^= 0xdf6e307f;
  i ^= i >> 17;
  i *= 1 | pattern >> 18;
  return float(i >> 8) * (1.0f / 16777216.0f);  // [0, 1)
}

// N samples on an m × n grid, m = ⌊√N⌋, n = ⌈N / m⌉; the divisors by N, m and n prepared once.
struct SampleGrid {
  uint32_t count, m, n;
  FastDivisor byCount, byM, byN;
  explicit SampleGrid(uint32_t spp)
      : count(spp), m(std::max(1u, uint32_t(std::sqrt(double(spp))))), n((spp + m - 1) / m), byCount(count), byM(m),
        byN(n) {}
};

inline Vec2f cmjSample(uint32_t s, const SampleGrid& g, uint32_t pattern) {
  s = permuteIndex(s, g.byCount, pattern * 0x51633e2d);
  const uint32_t column = g.byM.mod(s), row = g.byM.div(s);
  const uint32_t sx = permuteIndex(column, g.byM, pattern * 0x68bc21eb);
  const uint32_t sy = permuteIndex(row, g.byN, pattern * 0x02e5be93);
  const float jx = hashToUnitFloat(s, pattern * 0x967a889b);
  const float jy = hashToUnitFloat(s, pattern * 0x368cc8b7);
  Vec2f r((float(column) + (float(sy) + jx) / float(g.n)) / float(g.m),
          (float(row) + (float(sx) + jy) / float(g.m)) / float(g.n));
  // Guard the open interval against float rounding. (A comparison, not std::fmin, which without
  // -ffinite-math-only is a libm call per sample; the result is the same, NaN included.)
  constexpr float kBelowOne = 0x1.fffffep-1f;
  r.x = r.x < kBelowOne ? r.x : kBelowOne;
  r.y = r.y < kBelowOne ? r.y : kBelowOne;
  return r;
}

}  // namespace geri::detail
