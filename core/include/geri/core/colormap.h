// Colour maps for false-colour views of scalar fields (curvature and the like).
#pragma once

#include "geri/core/srgb.h"
#include "geri/core/vec.h"

#include <algorithm>
#include <cmath>

namespace geri {

enum class Colormap {
  Diverging,   // blue – light grey – red (Moreland 2009, "Diverging color maps for scientific visualization")
  Sequential,  // dark violet – teal – yellow (viridis; van der Walt & Smith 2015)
};

// The map's colour at t ∈ [0, 1] (clamped), as linear RGB for rendering. The control points are
// the maps' published sRGB values, interpolated in sRGB.
inline Vec3f colormapColour(Colormap map, float t) {
  struct Stop {
    float r, g, b;
  };
  static constexpr Stop kDiverging[] = {{59, 76, 192}, {141, 176, 254}, {221, 221, 221}, {244, 154, 123}, {180, 4, 38}};
  static constexpr Stop kSequential[] = {{68, 1, 84},    {71, 44, 122},   {59, 82, 139},  {44, 114, 142}, {33, 145, 140},
                                         {39, 173, 129}, {94, 201, 98},   {170, 220, 50}, {253, 231, 37}};
  const Stop* stops = map == Colormap::Diverging ? kDiverging : kSequential;
  const int count = map == Colormap::Diverging ? 5 : 9;
  if (!(t >= 0)) t = 0;  // also NaN
  t = std::min(t, 1.0f);
  const float x = t * float(count - 1);
  const int i = std::min(int(x), count - 2);
  const float f = x - float(i);
  auto channel = [&](float a, float b) { return linearFromSrgb(((1 - f) * a + f * b) / 255.0f); };
  return {channel(stops[i].r, stops[i + 1].r), channel(stops[i].g, stops[i + 1].g), channel(stops[i].b, stops[i + 1].b)};
}

}  // namespace geri
