#include "geri/compare/compare.h"

#include "geri/core/error.h"
#include "geri/core/srgb.h"
#include "oiio_module.h"


#include <algorithm>
#include <cmath>
#include <limits>

namespace geri {

namespace {

const std::vector<std::pair<Metric, const char*>>& metricTable() {
  static const std::vector<std::pair<Metric, const char*>> table{
      {Metric::MeanAbsoluteError, "mae"}, {Metric::Rmse, "rmse"},          {Metric::Psnr, "psnr"},
      {Metric::MaxError, "max"},          {Metric::RelativeMse, "relmse"}, {Metric::FractionOver, "over"},
      {Metric::Flip, "flip"}};
  return table;
}

bool hasChannel(const Image& image, const std::string& name) { return image.channelIndex(name) >= 0; }

std::vector<std::string> chooseChannels(const Image& reference, const Image& test, const CompareOptions& options) {
  if (!options.channels.empty()) return options.channels;
  std::vector<std::string> chosen;
  for (const char* c : {"R", "G", "B", "A"})
    if (hasChannel(reference, c) && hasChannel(test, c)) chosen.push_back(c);
  if (chosen.size() >= 3) return chosen;
  if (reference.channelNames == test.channelNames) return reference.channelNames;
  return {"R", "G", "B"};  // reported missing below, with the names each image has
}

std::string listChannels(const Image& image) {
  std::string s;
  for (const std::string& c : image.channelNames) s += (s.empty() ? "" : " ") + c;
  return s;
}

// The chosen channels of `image`, contiguous per pixel, with sRGB-encoded colour decoded when
// the other image is scene-linear (comparing a PNG with an EXR compares light with light).
std::vector<float> gatherChannels(const ComparedImage& source, const std::vector<int>& indices,
                                  const std::vector<std::string>& names, bool decodeSrgb) {
  const Image& image = *source.image;
  const size_t pixels = size_t(image.width) * size_t(image.height), n = indices.size();
  std::vector<float> out(pixels * n);
  for (size_t p = 0; p < pixels; ++p)
    for (size_t c = 0; c < n; ++c) {
      float v = image.pixels[p * image.channelCount() + size_t(indices[c])];
      if (decodeSrgb && names[c] != "A") v = linearFromSrgb(v);
      out[p * n + c] = v;
    }
  return out;
}

ErrorFigures figuresFor(const std::vector<float>& ref, const std::vector<float>& tst, int width, int height,
                        int channelCount, int channel, double pixelThreshold) {
  // OpenImageIO computes mean, RMS, maximum and threshold counts (in the OpenImageIO module,
  // loaded here when it is not yet); PSNR and relative MSE are ours.
  const int c0 = channel < 0 ? 0 : channel, c1 = channel < 0 ? channelCount : channel + 1;
  const detail::ImageComparison r = detail::oiioModule().compareImages(ref.data(), tst.data(), width, height,
                                                                       channelCount, c0, c1, float(pixelThreshold));
  ErrorFigures f;
  f.meanAbsoluteError = r.meanError;
  f.rmse = r.rmsError;
  f.psnr = r.rmsError > 0 ? 20.0 * std::log10(1.0 / r.rmsError) : std::numeric_limits<double>::infinity();
  f.maxError = r.maxError;
  f.maxX = r.maxX;
  f.maxY = r.maxY;
  f.fractionOver = double(r.overThreshold) / (double(width) * double(height));
  const size_t pixels = size_t(width) * size_t(height);
  double relative = 0;
  for (size_t p = 0; p < pixels; ++p)
    for (int c = c0; c < c1; ++c) {
      const double r0 = ref[p * size_t(channelCount) + size_t(c)], t0 = tst[p * size_t(channelCount) + size_t(c)];
      relative += (t0 - r0) * (t0 - r0) / (r0 * r0 + 0.01);
    }
  f.relativeMse = relative / (double(pixels) * (c1 - c0));
  return f;
}

}  // namespace

const char* metricName(Metric metric) {
  for (const auto& [m, name] : metricTable())
    if (m == metric) return name;
  return "?";
}

std::optional<Metric> parseMetric(const std::string& name) {
  for (const auto& [m, n] : metricTable())
    if (name == n) return m;
  return std::nullopt;
}

const std::vector<std::string>& metricNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& [m, n] : metricTable()) v.push_back(n);
    return v;
  }();
  return names;
}

bool withinThreshold(Metric metric, double value, double threshold) {
  if (std::isnan(value)) return false;
  return metric == Metric::Psnr ? value >= threshold : value <= threshold;
}

double Comparison::value(Metric metric) const {
  switch (metric) {
    case Metric::MeanAbsoluteError: return overall.meanAbsoluteError;
    case Metric::Rmse: return overall.rmse;
    case Metric::Psnr: return overall.psnr;
    case Metric::MaxError: return overall.maxError;
    case Metric::RelativeMse: return overall.relativeMse;
    case Metric::FractionOver: return overall.fractionOver;
    case Metric::Flip:
      if (!flip) throw InputError({}, "FLIP needs the R, G and B channels in both images");
      return flip->mean;
  }
  return NAN;
}

namespace {

struct Gathered {
  std::vector<std::string> names;
  std::vector<float> reference, test;
  bool decodeReference = false, decodeTest = false;
};

Gathered gather(const ComparedImage& reference, const ComparedImage& test, const CompareOptions& options) {
  const Image& ref = *reference.image;
  const Image& tst = *test.image;
  if (ref.width != tst.width || ref.height != tst.height)
    throw InputError({}, "image sizes differ: " + std::to_string(ref.width) + "x" + std::to_string(ref.height) +
                             " and " + std::to_string(tst.width) + "x" + std::to_string(tst.height));
  Gathered g;
  g.names = chooseChannels(ref, tst, options);
  std::vector<int> refIndex, testIndex;
  for (const std::string& c : g.names) {
    const int a = ref.channelIndex(c), b = tst.channelIndex(c);
    if (a < 0 || b < 0)
      throw InputError({}, "channel \"" + c + "\" is missing from the " + (a < 0 ? "first" : "second") +
                               " image, which has: " + listChannels(a < 0 ? ref : tst) +
                               " (choose channels with --channels)");
    refIndex.push_back(a);
    testIndex.push_back(b);
  }
  // Mixed encodings: bring the display-encoded one to linear so both hold light.
  g.decodeReference = reference.srgbEncoded && !test.srgbEncoded;
  g.decodeTest = test.srgbEncoded && !reference.srgbEncoded;
  g.reference = gatherChannels(reference, refIndex, g.names, g.decodeReference);
  g.test = gatherChannels(test, testIndex, g.names, g.decodeTest);
  // Equal values are no error, infinite ones included (depth is +inf where nothing was hit);
  // a non-finite value against anything else is the largest error a float can say.
  for (size_t i = 0; i < g.reference.size(); ++i) {
    float& a = g.reference[i];
    float& b = g.test[i];
    if (a == b) {
      a = b = 0.0f;
    } else if (!std::isfinite(a) || !std::isfinite(b)) {
      a = 0.0f;
      b = std::numeric_limits<float>::max();
    }
  }
  return g;
}

// Linear RGB planes for FLIP: decoded from sRGB where the file was display-encoded.
std::vector<float> linearRgb(const ComparedImage& source) {
  const Image& image = *source.image;
  const int r = image.channelIndex("R"), g = image.channelIndex("G"), b = image.channelIndex("B");
  const size_t pixels = size_t(image.width) * size_t(image.height);
  std::vector<float> rgb(pixels * 3);
  for (size_t p = 0; p < pixels; ++p) {
    const float* px = &image.pixels[p * image.channelCount()];
    const float v[3] = {px[r], px[g], px[b]};
    for (int c = 0; c < 3; ++c) {
      float x = std::isfinite(v[c]) ? v[c] : 0.0f;
      if (source.srgbEncoded) x = linearFromSrgb(x);
      rgb[p * 3 + size_t(c)] = x;
    }
  }
  return rgb;
}

bool hasRgb(const std::vector<std::string>& names) {
  for (const char* c : {"R", "G", "B"})
    if (std::find(names.begin(), names.end(), c) == names.end()) return false;
  return true;
}

}  // namespace

Comparison compareImages(const ComparedImage& reference, const ComparedImage& test, const CompareOptions& options) {
  const Gathered g = gather(reference, test, options);
  const Image& ref = *reference.image;
  Comparison result;
  result.width = ref.width;
  result.height = ref.height;
  const int n = int(g.names.size());
  for (int c = 0; c < n; ++c)
    result.channels.push_back({g.names[size_t(c)], figuresFor(g.reference, g.test, ref.width, ref.height, n, c,
                                                               options.pixelThreshold)});
  result.overall = figuresFor(g.reference, g.test, ref.width, ref.height, n, -1, options.pixelThreshold);
  if (options.flip && hasRgb(g.names)) {
    FlipOptions flipOptions;
    flipOptions.hdr = !reference.srgbEncoded || !test.srgbEncoded;
    result.flipHdr = flipOptions.hdr;
    result.flip = computeFlip(linearRgb(reference), linearRgb(test), ref.width, ref.height, flipOptions);
  }
  return result;
}

void heatColour(float t, float rgb[3]) {
  // Control points chosen to rise steadily in lightness, so the ramp reads in grey too.
  static const float ramp[6][3] = {{0.0f, 0.0f, 0.0f},  {0.30f, 0.05f, 0.45f}, {0.75f, 0.10f, 0.30f},
                                   {0.95f, 0.45f, 0.05f}, {1.0f, 0.85f, 0.20f}, {1.0f, 1.0f, 1.0f}};
  t = std::clamp(std::isfinite(t) ? t : 1.0f, 0.0f, 1.0f) * 5.0f;
  const int i = std::min(int(t), 4);
  const float f = t - float(i);
  for (int c = 0; c < 3; ++c) rgb[c] = ramp[i][c] * (1 - f) + ramp[i + 1][c] * f;
}

Image errorHeatMap(const ComparedImage& reference, const ComparedImage& test, const Comparison& comparison,
                   const CompareOptions& options) {
  Image heat;
  heat.width = comparison.width;
  heat.height = comparison.height;
  heat.channelNames = {"R", "G", "B"};
  const size_t pixels = size_t(heat.width) * size_t(heat.height);
  heat.pixels.resize(pixels * 3);
  std::vector<float> error(pixels);
  if (comparison.flip) {
    error = comparison.flip->errorMap;
  } else {
    const Gathered g = gather(reference, test, options);
    const size_t n = g.names.size();
    const float scale = comparison.overall.maxError > 0 ? float(1.0 / comparison.overall.maxError) : 0.0f;
    for (size_t p = 0; p < pixels; ++p) {
      float e = 0;
      for (size_t c = 0; c < n; ++c) e = std::max(e, std::fabs(g.test[p * n + c] - g.reference[p * n + c]));
      error[p] = e * scale;
    }
  }
  for (size_t p = 0; p < pixels; ++p) heatColour(error[p], &heat.pixels[p * 3]);
  return heat;
}

}  // namespace geri
