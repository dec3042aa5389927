#include "geri/imageio/warp.h"

#include "oiio_module.h"
#include "geri/core/error.h"

#include <nlohmann/json.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace geri {

namespace {

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void checkFilter(const std::string& filter) {
  const std::vector<std::string> names = warpFilterNames();
  if (std::find(names.begin(), names.end(), filter) != names.end()) return;
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  throw InputError({"--filter", 0, 0, ""}, "unknown filter \"" + filter + "\"; expected one of " + list);
}

void checkWholeFrame(const Image& image) {
  if (image.cropped())
    throw InputError({}, "warp: the image is a crop of a larger frame; expected it over its display window");
  if (image.width <= 0 || image.height <= 0) throw InputError({}, "warp: the image is empty");
}

// Overwrites the nearest-sample channels of `out` with the source pixel under each output
// pixel centre's source position, given by `sourceOf(x, y)` for the centre (x, y).
template <typename SourcePosition>
void resampleNearestChannels(const Image& source, Image& out, const SourcePosition& sourceOf) {
  std::vector<int> channels;
  for (size_t c = 0; c < source.channelCount(); ++c)
    if (nearestSampleChannel(source.channelNames[c])) channels.push_back(int(c));
  if (channels.empty()) return;
  tbb::parallel_for(tbb::blocked_range<int>(0, out.height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y)
      for (int x = 0; x < out.width; ++x) {
        WarpPoint p;
        const bool valid = sourceOf(x + 0.5, y + 0.5, p);
        const double fx = std::floor(p.x), fy = std::floor(p.y);
        const bool inside = valid && fx >= 0 && fy >= 0 && fx < source.width && fy < source.height;
        for (const int c : channels) out.at(x, y, c) = inside ? source.at(int(fx), int(fy), c) : 0.0f;
      }
  });
}

std::array<double, 9> inverse(const WarpMatrix& m) {
  const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                     m[2] * (m[3] * m[7] - m[4] * m[6]);
  return {(m[4] * m[8] - m[5] * m[7]) / det, (m[2] * m[7] - m[1] * m[8]) / det, (m[1] * m[5] - m[2] * m[4]) / det,
          (m[5] * m[6] - m[3] * m[8]) / det, (m[0] * m[8] - m[2] * m[6]) / det, (m[2] * m[3] - m[0] * m[5]) / det,
          (m[3] * m[7] - m[4] * m[6]) / det, (m[1] * m[6] - m[0] * m[7]) / det, (m[0] * m[4] - m[1] * m[3]) / det};
}

WarpPoint sub(WarpPoint a, WarpPoint b) { return {a.x - b.x, a.y - b.y}; }
double dot(WarpPoint a, WarpPoint b) { return a.x * b.x + a.y * b.y; }
// Beier & Neely's Perpendicular(): the vector turned a quarter, of the same length.
WarpPoint perpendicular(WarpPoint v) { return {-v.y, v.x}; }
double lengthOf(WarpPoint v) { return std::sqrt(dot(v, v)); }

// One line pair prepared for the field: the destination line PQ and the source line P′Q′.
struct FieldLine {
  WarpPoint p, direction, perp;          // P, Q − P, Perpendicular(Q − P) / |Q − P|
  double inverseLengthSquared, length;   // 1 / |Q − P|², |Q − P|
  WarpPoint sourceP, sourceDirection, sourcePerp;  // P′, Q′ − P′, Perpendicular(Q′ − P′) / |Q′ − P′|
  double weightNumerator;                // length^p
};

// The source position of the destination point X (Beier & Neely 1992, section 3.3, multiple lines):
// per line u = (X − P)·(Q − P) / |Q − P|², v = (X − P)·Perpendicular(Q − P) / |Q − P|,
// X′ = P′ + u·(Q′ − P′) + v·Perpendicular(Q′ − P′) / |Q′ − P′|, weighted by
// (length^p / (a + dist))^b, dist being |v| beside the segment and the distance to the nearer
// endpoint past its ends.
WarpPoint fieldSource(const std::vector<FieldLine>& lines, const FieldWarpOptions& options, WarpPoint x) {
  double sumX = 0, sumY = 0, weightSum = 0;
  for (const FieldLine& l : lines) {
    const WarpPoint d = sub(x, l.p);
    const double u = dot(d, l.direction) * l.inverseLengthSquared;
    const double v = dot(d, l.perp);
    const double sx = l.sourceP.x + u * l.sourceDirection.x + v * l.sourcePerp.x;
    const double sy = l.sourceP.y + u * l.sourceDirection.y + v * l.sourcePerp.y;
    double dist;
    if (u < 0) dist = lengthOf(d);
    else if (u > 1) dist = lengthOf(sub(x, {l.p.x + l.direction.x, l.p.y + l.direction.y}));
    else dist = std::abs(v);
    const double base = l.weightNumerator / (options.a + dist);
    const double weight = options.b == 2 ? base * base : options.b == 1 ? base : std::pow(base, options.b);
    sumX += (sx - x.x) * weight;
    sumY += (sy - x.y) * weight;
    weightSum += weight;
  }
  return {x.x + sumX / weightSum, x.y + sumY / weightSum};
}

std::vector<FieldLine> fieldLines(const std::vector<LinePair>& pairs, const FieldWarpOptions& options) {
  std::vector<FieldLine> lines;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const LinePair& pair = pairs[i];
    FieldLine l{};
    l.p = pair.to.start;
    l.direction = sub(pair.to.end, pair.to.start);
    l.length = lengthOf(l.direction);
    l.sourceP = pair.from.start;
    l.sourceDirection = sub(pair.from.end, pair.from.start);
    const double sourceLength = lengthOf(l.sourceDirection);
    if (!(l.length > 0) || !(sourceLength > 0) || !std::isfinite(l.length) || !std::isfinite(sourceLength))
      throw InputError({"", 0, 0, "pairs[" + std::to_string(i) + "]." + (l.length > 0 ? "from" : "to")},
                       "the line has zero length (or is not finite); expected two distinct endpoints");
    l.inverseLengthSquared = 1.0 / (l.length * l.length);
    const WarpPoint perp = perpendicular(l.direction);
    l.perp = {perp.x / l.length, perp.y / l.length};
    const WarpPoint sourcePerp = perpendicular(l.sourceDirection);
    l.sourcePerp = {sourcePerp.x / sourceLength, sourcePerp.y / sourceLength};
    l.weightNumerator = std::pow(l.length, options.p);
    lines.push_back(l);
  }
  return lines;
}

// JSON reading of the line pairs, with the element named in every complaint.
[[noreturn]] void badElement(const std::string& path, const std::string& element, const std::string& what) {
  throw InputError({path, 0, 0, element}, what);
}

WarpPoint readPoint(const nlohmann::json& j, const std::string& path, const std::string& element) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number())
    badElement(path, element, "expected a point [x, y] of two numbers, got " + j.dump());
  const WarpPoint p{j[0].get<double>(), j[1].get<double>()};
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) badElement(path, element, "the point is not finite");
  return p;
}

WarpLine readLine(const nlohmann::json& pair, const char* key, const std::string& path, const std::string& element) {
  const std::string at = element + "." + key;
  if (!pair.contains(key)) badElement(path, element, std::string("has no \"") + key + "\"; expected \"from\" and \"to\" lines");
  const nlohmann::json& j = pair[key];
  if (!j.is_array() || j.size() != 2) badElement(path, at, "expected a line [[x0, y0], [x1, y1]] of two points");
  WarpLine line{readPoint(j[0], path, at + "[0]"), readPoint(j[1], path, at + "[1]")};
  if (line.start.x == line.end.x && line.start.y == line.end.y)
    badElement(path, at, "the line has zero length (both endpoints at " + number(line.start.x) + ", " +
                             number(line.start.y) + "); expected two distinct endpoints");
  return line;
}

// The field warp's own resampling for the filters most used: a separable filter over the
// source, widened along each axis by the map's local minification (the extent of the output
// pixel's image, from the differences of neighbouring source positions; Heckbert 1989,
// "Fundamentals of Texture Mapping and Image Warping", the footprint of a pixel), so a
// shrinking warp averages what it drops instead of aliasing. Outside the source is black.
enum class FootprintKind { Box, Triangle, Lanczos3 };
struct FootprintFilter {
  const char* name;
  FootprintKind kind;
  double radius;  // in source pixels at unit scale
};
constexpr FootprintFilter footprintFilters[] = {
    {"box", FootprintKind::Box, 0.5}, {"triangle", FootprintKind::Triangle, 1.0}, {"lanczos3", FootprintKind::Lanczos3, 3.0}};

const FootprintFilter* footprintFilter(const std::string& name) {
  for (const FootprintFilter& f : footprintFilters)
    if (name == f.name) return &f;
  return nullptr;
}

constexpr double pi = 3.14159265358979323846;

// lanczos3(x) = sinc(x)·sinc(x/3) on |x| < 3, with sinc(x) = sin(πx)/(πx), tabulated at 1/1024
// steps and interpolated linearly (error below 1e-6); exactly 1 at 0 and 0 at ±1, ±2, so a
// sample at a pixel centre returns that pixel.
double lanczos3(double x) {
  constexpr int steps = 1024;
  static const std::vector<double> table = [] {
    std::vector<double> t(3 * steps + 2, 0.0);
    for (int i = 1; i < 3 * steps; ++i) {
      const double px = pi * i / steps;
      t[size_t(i)] = i % steps == 0 ? 0.0 : 3 * std::sin(px) * std::sin(px / 3) / (px * px);
    }
    t[0] = 1;
    return t;
  }();
  const double at = std::abs(x) * steps;
  if (at >= 3 * steps) return 0;
  const int i = int(at);
  const double f = at - i;
  return table[size_t(i)] + f * (table[size_t(i) + 1] - table[size_t(i)]);
}

double filterWeight(FootprintKind kind, double x) {
  switch (kind) {
    case FootprintKind::Box: return (x >= -0.5 && x < 0.5) ? 1.0 : 0.0;
    case FootprintKind::Triangle: return std::max(0.0, 1 - std::abs(x));
    case FootprintKind::Lanczos3: return lanczos3(x);
  }
  return 0;
}

// The weights of the source pixels along one axis for a sample at `position` (continuous
// coordinate) with the filter stretched by `scale` >= 1; `first` is the first pixel's index.
void axisWeights(const FootprintFilter& f, double position, double scale, int& first, std::vector<double>& weights) {
  const double reach = f.radius * scale;
  first = int(std::ceil(position - 0.5 - reach));
  const int last = int(std::floor(position - 0.5 + reach));
  weights.clear();
  for (int i = first; i <= last; ++i) weights.push_back(filterWeight(f.kind, (i + 0.5 - position) / scale));
}

Image sampleFootprints(const Image& source, const std::vector<WarpPoint>& sourceOf, const FootprintFilter& filter) {
  const int width = source.width, height = source.height;
  const size_t channels = source.channelCount();
  Image out;
  out.width = width;
  out.height = height;
  out.channelNames = source.channelNames;
  out.pixels.assign(size_t(width) * size_t(height) * channels, 0.0f);
  const auto at = [&](int x, int y) { return sourceOf[size_t(y) * size_t(width) + size_t(x)]; };
  constexpr double maxScale = 64;  // a bound on the work per pixel under extreme minification
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    std::vector<double> wx, wy, sum(channels);
    for (int y = rows.begin(); y != rows.end(); ++y)
      for (int x = 0; x < width; ++x) {
        const WarpPoint p = at(x, y);
        if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
        // The Jacobian's columns by central differences (one-sided at the border).
        const int x0 = std::max(x - 1, 0), x1 = std::min(x + 1, width - 1);
        const int y0 = std::max(y - 1, 0), y1 = std::min(y + 1, height - 1);
        const WarpPoint ax = at(x0, y), bx = at(x1, y), ay = at(x, y0), by = at(x, y1);
        const double dxdx = x1 > x0 ? (bx.x - ax.x) / (x1 - x0) : 1, dydx = x1 > x0 ? (bx.y - ax.y) / (x1 - x0) : 0;
        const double dxdy = y1 > y0 ? (by.x - ay.x) / (y1 - y0) : 0, dydy = y1 > y0 ? (by.y - ay.y) / (y1 - y0) : 1;
        // Below 1 + 1e-6 (rounding of a rigid map) the filter keeps its own width.
        const auto footprint = [&](double extent) { return extent < 1 + 1e-6 ? 1.0 : std::min(maxScale, extent); };
        const double scaleX = footprint(std::abs(dxdx) + std::abs(dxdy));
        const double scaleY = footprint(std::abs(dydx) + std::abs(dydy));
        int firstX, firstY;
        axisWeights(filter, p.x, scaleX, firstX, wx);
        axisWeights(filter, p.y, scaleY, firstY, wy);
        double wxSum = 0, wySum = 0;
        for (const double w : wx) wxSum += w;
        for (const double w : wy) wySum += w;
        const double total = wxSum * wySum;
        if (total == 0) continue;
        std::fill(sum.begin(), sum.end(), 0.0);
        for (size_t j = 0; j < wy.size(); ++j) {
          const int sy = firstY + int(j);
          if (sy < 0 || sy >= height || wy[j] == 0) continue;
          for (size_t i = 0; i < wx.size(); ++i) {
            const int sx = firstX + int(i);
            if (sx < 0 || sx >= width || wx[i] == 0) continue;
            const double w = wx[i] * wy[j];
            const float* pixel = &source.pixels[(size_t(sy) * size_t(width) + size_t(sx)) * channels];
            for (size_t c = 0; c < channels; ++c) sum[c] += w * pixel[c];
          }
        }
        float* o = &out.pixels[(size_t(y) * size_t(width) + size_t(x)) * channels];
        for (size_t c = 0; c < channels; ++c) o[c] = float(sum[c] / total);
      }
  });
  return out;
}

}  // namespace

WarpMatrix affineWarpMatrix(const std::array<double, 6>& m) {
  return {m[0], m[1], m[2], m[3], m[4], m[5], 0, 0, 1};
}

std::string singularMatrixProblem(const WarpMatrix& m) {
  for (const double v : m)
    if (!std::isfinite(v)) return "it holds a value that is not finite";
  const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                     m[2] * (m[3] * m[7] - m[4] * m[6]);
  double scale = 0;
  for (const double v : m) scale = std::max(scale, std::abs(v));
  if (!(std::abs(det) > 1e-12 * scale * scale * scale))
    return "it is singular (determinant " + number(det) + "); expected an invertible map";
  return "";
}

bool nearestSampleChannel(const std::string& name) {
  return name == "Z" || name == "objectId" || name.rfind("Crypto", 0) == 0;
}

std::vector<std::string> warpFilterNames() { return detail::oiioModule().warpFilterNames(); }

Image warpByMatrix(const Image& source, const WarpMatrix& m, const std::string& filter) {
  checkWholeFrame(source);
  checkFilter(filter);
  const std::string problem = singularMatrixProblem(m);
  if (!problem.empty()) throw InputError({"matrix", 0, 0, ""}, problem);
  Image out = detail::oiioModule().warpByMatrix(source, m, filter);
  const WarpMatrix inputFromOutput = inverse(m);
  resampleNearestChannels(source, out, [&](double x, double y, WarpPoint& p) {
    const WarpMatrix& n = inputFromOutput;
    const double w = n[6] * x + n[7] * y + n[8];
    if (!(w > 0)) return false;  // behind the projection
    p = {(n[0] * x + n[1] * y + n[2]) / w, (n[3] * x + n[4] * y + n[5]) / w};
    return true;
  });
  return out;
}

Image warpByLines(const Image& source, const std::vector<LinePair>& pairs, const FieldWarpOptions& options,
                  const std::string& filter) {
  checkWholeFrame(source);
  checkFilter(filter);
  if (pairs.empty()) throw InputError({"", 0, 0, "pairs"}, "no line pairs; expected at least one");
  if (!(options.a > 0) || !(options.b >= 0) || !(options.p >= 0))
    throw InputError({"", 0, 0, ""}, "field warp weights: expected a > 0, b >= 0, p >= 0");
  const std::vector<FieldLine> lines = fieldLines(pairs, options);

  // The source position of every output pixel centre.
  const int width = source.width, height = source.height;
  std::vector<WarpPoint> sourceOf(size_t(width) * size_t(height));
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y)
      for (int x = 0; x < width; ++x)
        sourceOf[size_t(y) * size_t(width) + size_t(x)] = fieldSource(lines, options, {x + 0.5, y + 0.5});
  });

  Image out;
  const FootprintFilter* own = footprintFilter(filter);
  if (own) {
    out = sampleFootprints(source, sourceOf, *own);
  } else {
    // Any other OpenImageIO filter: st_warp, which clamps positions outside the source to its
    // edge where warpByMatrix() sees black. The source gets a black border wider than the
    // filters' reach, so the field warp sees black there too.
    const int border = 8;
    Image padded;
    padded.width = width + 2 * border;
    padded.height = height + 2 * border;
    padded.channelNames = source.channelNames;
    const size_t channels = source.channelCount();
    padded.pixels.assign(size_t(padded.width) * size_t(padded.height) * channels, 0.0f);
    for (int y = 0; y < height; ++y)
      std::copy_n(&source.pixels[size_t(y) * size_t(width) * channels], size_t(width) * channels,
                  &padded.pixels[(size_t(y + border) * size_t(padded.width) + size_t(border)) * channels]);
    // st: the source positions as fractions of the padded source's size.
    std::vector<float> stPixels(size_t(width) * size_t(height) * 2);
    for (size_t i = 0; i < sourceOf.size(); ++i) {
      stPixels[2 * i] = float((sourceOf[i].x + border) / padded.width);
      stPixels[2 * i + 1] = float((sourceOf[i].y + border) / padded.height);
    }
    out = detail::oiioModule().stWarp(padded, stPixels, source, filter);
  }
  resampleNearestChannels(source, out, [&](double x, double y, WarpPoint& p) {
    p = sourceOf[size_t(y) * size_t(width) + size_t(x)];
    return true;
  });
  return out;
}

std::vector<WarpLine> interpolatedLines(const std::vector<LinePair>& pairs, double t) {
  std::vector<WarpLine> lines;
  const auto mix = [t](WarpPoint a, WarpPoint b) { return WarpPoint{(1 - t) * a.x + t * b.x, (1 - t) * a.y + t * b.y}; };
  for (const LinePair& p : pairs) lines.push_back({mix(p.from.start, p.to.start), mix(p.from.end, p.to.end)});
  return lines;
}

void checkMorphable(const Image& first, const Image& second, const std::string& firstName,
                    const std::string& secondName) {
  if (first.width != second.width || first.height != second.height)
    throw InputError({secondName, 0, 0, ""}, "its size " + std::to_string(second.width) + "x" +
                                                 std::to_string(second.height) + " differs from that of " + firstName +
                                                 " (" + std::to_string(first.width) + "x" +
                                                 std::to_string(first.height) + "); expected images of one size");
  if (first.channelNames != second.channelNames) {
    std::string a, b;
    for (const std::string& n : first.channelNames) a += (a.empty() ? "" : " ") + n;
    for (const std::string& n : second.channelNames) b += (b.empty() ? "" : " ") + n;
    throw InputError({secondName, 0, 0, ""}, "its channels (" + b + ") differ from those of " + firstName + " (" + a +
                                                 "); expected the same channels");
  }
}

void checkInterpolatedLines(const std::vector<LinePair>& pairs, double t, const std::string& linesFile) {
  const std::vector<WarpLine> between = interpolatedLines(pairs, t);
  for (size_t i = 0; i < pairs.size(); ++i) {
    const WarpLine& l = between[i];
    if (l.start.x == l.end.x && l.start.y == l.end.y)
      throw InputError({linesFile, 0, 0, "pairs[" + std::to_string(i) + "]"},
                       "at t = " + number(t) + " the interpolated line has zero length (its two lines run in opposite "
                       "directions); expected lines whose endpoints do not meet on the way");
  }
}

Image morphFrame(const Image& first, const Image& second, const std::vector<LinePair>& pairs, double t,
                 const FieldWarpOptions& options, const std::string& filter, const std::string& firstName,
                 const std::string& secondName) {
  checkMorphable(first, second, firstName, secondName);
  checkInterpolatedLines(pairs, t);
  const std::vector<WarpLine> between = interpolatedLines(pairs, t);
  std::vector<LinePair> toFirst, toSecond;
  for (size_t i = 0; i < pairs.size(); ++i) {
    toFirst.push_back({pairs[i].from, between[i]});
    toSecond.push_back({pairs[i].to, between[i]});
  }
  Image a = warpByLines(first, toFirst, options, filter);
  const Image b = warpByLines(second, toSecond, options, filter);
  const size_t channels = a.channelCount();
  std::vector<bool> nearest(channels);
  for (size_t c = 0; c < channels; ++c) nearest[c] = nearestSampleChannel(a.channelNames[c]);
  const float wa = float(1 - t), wb = float(t);
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const size_t c = i % channels;
    a.pixels[i] = nearest[c] ? (t < 0.5 ? a.pixels[i] : b.pixels[i]) : wa * a.pixels[i] + wb * b.pixels[i];
  }
  return a;
}

std::vector<LinePair> readLinePairs(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError({path, 0, 0, ""}, "line-pairs file does not exist");
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw InputError({path, 0, 0, ""}, "cannot read the line-pairs file");
  const std::string s = text.str();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(s);
  } catch (const nlohmann::json::parse_error& e) {
    // Where the parser stopped, as a line and column.
    const size_t at = std::min(e.byte > 0 ? e.byte - 1 : 0, s.size());
    int line = 1, column = 1;
    for (size_t i = 0; i < at; ++i) {
      if (s[i] == '\n') ++line, column = 1;
      else ++column;
    }
    throw InputError({path, line, column, ""}, "not valid JSON; expected {\"pairs\": [{\"from\": [[x0, y0], [x1, y1]], "
                                               "\"to\": [[x0, y0], [x1, y1]]}, ...]}");
  }
  if (!j.is_object() || !j.contains("pairs"))
    badElement(path, "", "has no \"pairs\"; expected {\"pairs\": [{\"from\": [[x0, y0], [x1, y1]], \"to\": [...]}, ...]}");
  for (const auto& item : j.items())
    if (item.key() != "pairs") badElement(path, item.key(), "unknown key; expected only \"pairs\"");
  const nlohmann::json& list = j["pairs"];
  if (!list.is_array() || list.empty()) badElement(path, "pairs", "expected a non-empty list of line pairs");
  std::vector<LinePair> pairs;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string element = "pairs[" + std::to_string(i) + "]";
    const nlohmann::json& pair = list[i];
    if (!pair.is_object()) badElement(path, element, "expected an object {\"from\": ..., \"to\": ...}");
    for (const auto& item : pair.items())
      if (item.key() != "from" && item.key() != "to")
        badElement(path, element + "." + item.key(), "unknown key; expected \"from\" and \"to\"");
    pairs.push_back({readLine(pair, "from", path, element), readLine(pair, "to", path, element)});
  }
  return pairs;
}

// Through OpenImageIO, which reads and writes every format and keeps each channel's stored type.
WarpImageFile readWarpImage(const std::string& path) { return detail::oiioModule().readWarpImage(path); }

void writeWarpImage(const Image& image, const WarpImageFile& like, const std::string& path) {
  detail::oiioModule().writeWarpImage(image, like, path);
}

}  // namespace geri
