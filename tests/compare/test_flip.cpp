// Tests of FLIP (Andersson et al., "FLIP: A Difference Evaluator for Alternating Images", HPG 2020) and HDR-FLIP (Andersson, Nilsson, Shirley, Akenine-Möller, "Visualizing Errors in Rendered High Dynamic Range Images", EG 2021 short papers).
#include "geri/compare/flip.h"

#include "flip_internal.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <stdexcept>
#include <vector>

namespace {

using Rgb = std::vector<float>;
namespace fi = geri::flip_internal;

Rgb flat(int w, int h, float r, float g, float b) {
  Rgb img(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  for (std::size_t i = 0; i < img.size(); i += 3) {
    img[i] = r;
    img[i + 1] = g;
    img[i + 2] = b;
  }
  return img;
}

// Checkerboard (8-pixel squares) modulated by horizontal and vertical gradients, in colour.
Rgb textured(int w, int h) {
  Rgb img(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float check = ((x / 8 + y / 8) % 2) ? 0.8f : 0.15f;
      const float gx = (x + 0.5f) / w, gy = (y + 0.5f) / h;
      const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)) * 3;
      img[i] = check * (0.3f + 0.7f * gx);
      img[i + 1] = check * (0.3f + 0.7f * gy);
      img[i + 2] = 0.5f * check + 0.3f * (1.0f - gx);
    }
  return img;
}

// Separable Gaussian blur with edge clamping, written independently of the implementation.
Rgb blur(const Rgb& img, int w, int h, double sigma) {
  const int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> k(static_cast<std::size_t>(2 * r + 1));
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += k[static_cast<std::size_t>(i + r)] = std::exp(-i * i / (2 * sigma * sigma));
  for (double& v : k) v /= sum;
  auto at = [&](const Rgb& src, int x, int y, int c) {
    x = std::clamp(x, 0, w - 1);
    y = std::clamp(y, 0, h - 1);
    return double(src[(static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)) * 3 + static_cast<std::size_t>(c)]);
  };
  Rgb tmp(img.size()), out(img.size());
  for (int pass = 0; pass < 2; ++pass) {
    const Rgb& src = pass == 0 ? img : tmp;
    Rgb& dst = pass == 0 ? tmp : out;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c) {
          double s = 0;
          for (int i = -r; i <= r; ++i)
            s += k[static_cast<std::size_t>(i + r)] * (pass == 0 ? at(src, x + i, y, c) : at(src, x, y + i, c));
          dst[(static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)) * 3 + static_cast<std::size_t>(c)] = float(s);
        }
  }
  return out;
}

std::size_t argmax(const std::vector<float>& v) {
  return static_cast<std::size_t>(std::max_element(v.begin(), v.end()) - v.begin());
}

// ---- Hand computation of colours from the standard sRGB (IEC 61966-2-1) matrix ----
const double kStdXyz[9] = {0.4124, 0.3576, 0.1805, 0.2126, 0.7152, 0.0722, 0.0193, 0.1192, 0.9505};

struct Lab3 {
  double L, a, b;
};

Lab3 handLab(double r, double g, double b) {
  const double white[3] = {kStdXyz[0] + kStdXyz[1] + kStdXyz[2], kStdXyz[3] + kStdXyz[4] + kStdXyz[5], kStdXyz[6] + kStdXyz[7] + kStdXyz[8]};
  double t[3];
  for (int i = 0; i < 3; ++i) t[i] = (kStdXyz[3 * i] * r + kStdXyz[3 * i + 1] * g + kStdXyz[3 * i + 2] * b) / white[i];
  auto f = [](double v) { return v > 216.0 / 24389.0 ? std::cbrt(v) : v * 841.0 / 108.0 + 4.0 / 29.0; };
  return {116 * f(t[1]) - 16, 500 * (f(t[0]) - f(t[1])), 200 * (f(t[1]) - f(t[2]))};
}

}  // namespace

TEST_SUITE("flip") {
  TEST_CASE("default viewing conditions give about 67 pixels per degree") {
    // 0.7 m * (3840 px / 0.7 m) * pi / 180.
    CHECK(geri::defaultPixelsPerDegree() == doctest::Approx(3840.0 * 3.14159265358979 / 180.0).epsilon(1e-12));
    CHECK(geri::defaultPixelsPerDegree() == doctest::Approx(67.0206).epsilon(1e-5));
  }

  TEST_CASE("filters at the default ppd: radii and normalisation") {
    const double ppd = geri::defaultPixelsPerDegree();
    const fi::SpatialFilter s = fi::makeSpatialFilter(ppd);
    // 3 sigma of the widest Gaussian: b = 0.04, sigma = sqrt(0.04 / (2 pi^2)) degrees.
    CHECK(s.radius == static_cast<int>(std::ceil(3 * std::sqrt(0.04 / (2 * fi::kPi * fi::kPi)) * ppd)));
    CHECK(s.radius == 10);
    CHECK(s.channel[0].terms.size() == 1);
    CHECK(s.channel[1].terms.size() == 1);
    CHECK(s.channel[2].terms.size() == 2);
    for (const auto& c : s.channel) {
      double weightSum = 0;
      for (float w : c.weights) weightSum += w;
      CHECK(weightSum == doctest::Approx(1.0).epsilon(1e-6));
      for (const auto& t : c.terms) {
        double sum = t.w[0];
        for (std::size_t k = 1; k < t.w.size(); ++k) sum += 2 * t.w[k];
        CHECK(sum == doctest::Approx(1.0).epsilon(1e-6));
      }
    }
    // Blue-yellow: term weights are c_i E_i^2 with c_i = a_i sqrt(pi / b_i), E_i the 1D sums.
    double mass[2];
    const double a[2] = {34.1, 13.5}, b[2] = {0.04, 0.025};
    for (int i = 0; i < 2; ++i) {
      double e = 0;
      for (int k = -s.radius; k <= s.radius; ++k) e += std::exp(-fi::kPi * fi::kPi * (k / ppd) * (k / ppd) / b[i]);
      mass[i] = a[i] * std::sqrt(fi::kPi / b[i]) * e * e;
    }
    CHECK(s.channel[2].weights[0] == doctest::Approx(mass[0] / (mass[0] + mass[1])).epsilon(1e-5));

    const fi::FeatureFilter f = fi::makeFeatureFilter(ppd);
    CHECK(f.sigma == doctest::Approx(0.5 * 0.082 * ppd));
    CHECK(f.radius == 9);
    double g = f.gauss.w[0], pos = 0, neg = 0, edgePos = 0;
    for (std::size_t k = 1; k < f.gauss.w.size(); ++k) g += 2 * f.gauss.w[k];
    CHECK(g == doctest::Approx(1.0).epsilon(1e-6));
    CHECK(f.edge.antisymmetric);
    CHECK(f.edge.w[0] == 0.0f);
    for (std::size_t k = 1; k < f.edge.w.size(); ++k) edgePos += std::abs(f.edge.w[k]);
    CHECK(edgePos == doctest::Approx(1.0).epsilon(1e-6));  // positive side 1, negative side -1
    for (std::size_t k = 0; k < f.point.w.size(); ++k) {
      const double w = (k == 0 ? 1 : 2) * double(f.point.w[k]);
      (w > 0 ? pos : neg) += w;
    }
    CHECK(pos == doctest::Approx(1.0).epsilon(1e-6));
    CHECK(neg == doctest::Approx(-1.0).epsilon(1e-6));
  }

  TEST_CASE("YCxCz and L*a*b* of a few colours, checked by hand") {
    float Y, Cx, Cz;
    fi::rgbToYCxCz(1.0f, 1.0f, 1.0f, Y, Cx, Cz);  // white: Y = 116 - 16
    CHECK(Y == doctest::Approx(100.0).epsilon(1e-6));
    CHECK(Cx == doctest::Approx(0.0).epsilon(1e-4));
    CHECK(Cz == doctest::Approx(0.0).epsilon(1e-4));
    fi::rgbToYCxCz(0.0f, 0.0f, 0.0f, Y, Cx, Cz);  // black: Y = -16
    CHECK(Y == doctest::Approx(-16.0));
    CHECK(Cx == 0.0f);
    CHECK(Cz == 0.0f);
    fi::rgbToYCxCz(0.18f, 0.18f, 0.18f, Y, Cx, Cz);  // grey: linear, no cube root
    CHECK(Y == doctest::Approx(116 * 0.18 - 16).epsilon(1e-5));
    CHECK(std::abs(Cx) < 1e-4);
    CHECK(std::abs(Cz) < 1e-4);
    // Red: X/Xw = 0.4124/0.9505, Y = 0.2126, Z/Zw = 0.0193/1.0890.
    fi::rgbToYCxCz(1.0f, 0.0f, 0.0f, Y, Cx, Cz);
    const double xr = 0.4124 / (0.4124 + 0.3576 + 0.1805), zr = 0.0193 / (0.0193 + 0.1192 + 0.9505);
    CHECK(Y == doctest::Approx(116 * 0.2126 - 16).epsilon(1e-3));
    CHECK(Cx == doctest::Approx(500 * (xr - 0.2126)).epsilon(1e-3));
    CHECK(Cz == doctest::Approx(200 * (0.2126 - zr)).epsilon(1e-3));

    // YCxCz -> RGB round trip.
    float r, g, b;
    fi::rgbToYCxCz(0.2f, 0.6f, 0.9f, Y, Cx, Cz);
    fi::yCxCzToRgb(Y, Cx, Cz, r, g, b);
    CHECK(r == doctest::Approx(0.2).epsilon(1e-5));
    CHECK(g == doctest::Approx(0.6).epsilon(1e-5));
    CHECK(b == doctest::Approx(0.9).epsilon(1e-5));

    // L*a*b*: published values for the sRGB primaries (D65), white, and two greys by hand.
    struct Case {
      float r, g, b;
      double L, a, bb;
    };
    const double greyL = 116 * std::cbrt(0.18) - 16;                         // 49.496, cube-root branch
    const double darkL = 116 * (0.005 / (3 * (6.0 / 29) * (6.0 / 29)) + 4.0 / 29) - 16;  // 4.516, linear branch
    const Case cases[] = {{1, 1, 1, 100, 0, 0},          {0, 0, 0, 0, 0, 0},           {1, 0, 0, 53.24, 80.09, 67.20},
                          {0, 1, 0, 87.73, -86.18, 83.18}, {0, 0, 1, 32.30, 79.19, -107.86}, {0.18f, 0.18f, 0.18f, greyL, 0, 0},
                          {0.005f, 0.005f, 0.005f, darkL, 0, 0}};
    for (const Case& c : cases) {
      CAPTURE(c.r);
      CAPTURE(c.g);
      CAPTURE(c.b);
      float L, A, B;
      fi::rgbToLab(c.r, c.g, c.b, L, A, B);
      CHECK(std::abs(L - c.L) < 0.05);
      CHECK(std::abs(A - c.a) < 0.05);
      CHECK(std::abs(B - c.bb) < 0.05);
      const auto exact = fi::rgbToLabExact({c.r, c.g, c.b});
      CHECK(std::abs(exact[0] - L) < 1e-3);
      CHECK(std::abs(exact[1] - A) < 1e-3);
      CHECK(std::abs(exact[2] - B) < 1e-3);
    }
  }

  TEST_CASE("fast float math matches libm") {
    for (float x = 1e-6f; x < 300.0f; x *= 1.37f) {
      CAPTURE(x);
      CHECK(fi::fastLog2(x) == doctest::Approx(std::log2(double(x))).epsilon(2e-7).scale(1));
      CHECK(fi::fastPow(x, 0.7f) == doctest::Approx(std::pow(double(x), 0.7)).epsilon(1e-6));
      CHECK(fi::fastPow(x, 1.0f / 3.0f) == doctest::Approx(std::cbrt(double(x))).epsilon(1e-6));
    }
    for (float t = 1e-9f; t < 1e9f; t *= 1.173f) CHECK(fi::fastCbrt(t) == doctest::Approx(std::cbrt(double(t))).epsilon(3e-7));
    CHECK(fi::fastCbrt(1.0f) == doctest::Approx(1.0).epsilon(1e-7));
    CHECK(fi::fastCbrt(0.008857f) == doctest::Approx(std::cbrt(0.008857)).epsilon(2e-7));
    for (float y = -120.0f; y < 120.0f; y += 0.731f) CHECK(fi::fastExp2(y) == doctest::Approx(std::exp2(double(y))).epsilon(1e-6));
    CHECK(fi::fastPow(0.0f, 0.7f) == 0.0f);
    CHECK(fi::fastPow(0.0f, 0.0f) == 1.0f);
    CHECK(fi::fastPow(1.0f, 0.3f) == 1.0f);
  }

  TEST_CASE("identical images give exactly zero") {
    const int w = 48, h = 40;
    const Rgb img = textured(w, h);
    const geri::FlipResult ldr = geri::computeFlip(img, img, w, h);
    CHECK(ldr.mean == 0.0);
    CHECK(std::all_of(ldr.errorMap.begin(), ldr.errorMap.end(), [](float e) { return e == 0.0f; }));
    CHECK(ldr.exposureMap.empty());

    Rgb hdrImg = img;
    for (std::size_t i = 0; i < hdrImg.size(); ++i) hdrImg[i] *= float(1 + (i % 97));  // up to ~100
    geri::FlipOptions o;
    o.hdr = true;
    const geri::FlipResult hdr = geri::computeFlip(hdrImg, hdrImg, w, h, o);
    CHECK(hdr.mean == 0.0);
    CHECK(std::all_of(hdr.errorMap.begin(), hdr.errorMap.end(), [](float e) { return e == 0.0f; }));
    CHECK(hdr.exposures >= 2);
  }

  TEST_CASE("score grows with the blur of a textured image") {
    const int w = 96, h = 80;
    const Rgb ref = textured(w, h);
    double previous = 0;
    for (double sigma : {0.5, 1.0, 1.5, 2.5, 4.0}) {
      CAPTURE(sigma);
      const double score = geri::computeFlip(ref, blur(ref, w, h, sigma), w, h).mean;
      CHECK(score > previous);
      previous = score;
    }
    CHECK(previous < 1.0);
  }

  TEST_CASE("score grows with the amplitude of added noise") {
    const int w = 96, h = 80;
    const Rgb ref = textured(w, h);
    std::mt19937 rng(12345);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    Rgb noise(ref.size());
    for (float& n : noise) n = u(rng);
    for (bool hdr : {false, true}) {
      CAPTURE(hdr);
      geri::FlipOptions o;
      o.hdr = hdr;
      double previous = 0;
      for (float amplitude : {0.01f, 0.03f, 0.1f, 0.2f, 0.4f}) {
        CAPTURE(amplitude);
        Rgb test = ref;
        for (std::size_t i = 0; i < test.size(); ++i) test[i] = std::max(0.0f, test[i] + amplitude * noise[i]);
        const double score = geri::computeFlip(ref, test, w, h, o).mean;
        CHECK(score > previous);
        previous = score;
      }
    }
  }

  TEST_CASE("a single differing pixel on a flat field gives a local error peaking there") {
    const int w = 41, h = 37, px = 20, py = 17;
    const Rgb ref = flat(w, h, 0.4f, 0.4f, 0.4f);
    for (const float value : {0.0f, 0.6f, 1.0f}) {
      CAPTURE(value);
      Rgb test = ref;
      const std::size_t i = (static_cast<std::size_t>(py) * w + px) * 3;
      test[i] = test[i + 1] = test[i + 2] = value;
      const geri::FlipResult r = geri::computeFlip(ref, test, w, h);
      CHECK(argmax(r.errorMap) == static_cast<std::size_t>(py) * w + px);
      CHECK(r.errorMap[static_cast<std::size_t>(py) * w + px] > 0.05f);
      // Local: nothing beyond the filters' reach (spatial radius 10 pixels at ~67 ppd).
      CHECK(r.errorMap[0] == 0.0f);
      CHECK(r.errorMap[static_cast<std::size_t>(py) * w + px + 12] < 1e-6f);
      CHECK(r.errorMap[static_cast<std::size_t>(py) * w + px + 3] < r.errorMap[static_cast<std::size_t>(py) * w + px + 1]);
    }
  }

  TEST_CASE("error values stay in [0,1], also for wild inputs") {
    const int w = 33, h = 29;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.5f, 3.0f);
    Rgb a(static_cast<std::size_t>(w) * h * 3), b(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      a[i] = u(rng);
      b[i] = u(rng) * u(rng);
    }
    a[5] = NAN;
    b[7] = INFINITY;
    b[8] = -INFINITY;
    for (bool hdr : {false, true}) {
      geri::FlipOptions o;
      o.hdr = hdr;
      const geri::FlipResult r = geri::computeFlip(a, b, w, h, o);
      REQUIRE(r.errorMap.size() == static_cast<std::size_t>(w) * h);
      CHECK(std::all_of(r.errorMap.begin(), r.errorMap.end(), [](float e) { return e >= 0.0f && e <= 1.0f; }));
      CHECK(r.mean > 0.0);
      CHECK(r.mean <= 1.0);
      if (hdr) CHECK(std::all_of(r.exposureMap.begin(), r.exposureMap.end(), [](float e) { return e >= 0.0f && e <= 1.0f; }));
    }
    // Saturated primaries against each other, including green vs blue (the cmax pair).
    const float colours[][3] = {{0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 0}, {0, 0, 0}, {1, 1, 1}, {1, 0, 0}, {0, 1, 1}};
    for (const auto& c1 : colours)
      for (const auto& c2 : colours) {
        const geri::FlipResult r = geri::computeFlip(flat(8, 8, c1[0], c1[1], c1[2]), flat(8, 8, c2[0], c2[1], c2[2]), 8, 8);
        CHECK(r.mean >= 0.0);
        CHECK(r.mean <= 1.0);
      }
  }

  TEST_CASE("black vs white flat images: the value computed by hand") {
    // Flat fields: the CSF filters reproduce the constants and the edge/point responses vanish,
    // so ΔE = ΔEc. White is L*a*b* (100, 0, 0), black (0, 0, 0) -> HyAB = 100.
    const double qc = 0.7, pc = 0.4, pt = 0.95;
    const Lab3 green = handLab(0, 1, 0), blue = handLab(0, 0, 1);
    // Hunt: a, b scaled by L / 100.
    const double ga = green.L / 100 * green.a, gb = green.L / 100 * green.b;
    const double ba = blue.L / 100 * blue.a, bb = blue.L / 100 * blue.b;
    const double cmax = std::pow(std::abs(green.L - blue.L) + std::hypot(ga - ba, gb - bb), qc);
    CHECK(cmax == doctest::Approx(41.4).epsilon(1e-2));  // (55.43 + 147.9)^0.7
    const double d = std::pow(100.0, qc);               // 25.12 > pc * cmax
    REQUIRE(d > pc * cmax);
    const double expected = pt + (d - pc * cmax) / (cmax - pc * cmax) * (1 - pt);
    CHECK(expected == doctest::Approx(0.967).epsilon(1e-3));
    CHECK(fi::maxColorDistance() == doctest::Approx(cmax).epsilon(2e-4));

    const int w = 24, h = 20;
    const geri::FlipResult r = geri::computeFlip(flat(w, h, 0, 0, 0), flat(w, h, 1, 1, 1), w, h);
    CHECK(r.mean == doctest::Approx(expected).epsilon(2e-4));
    for (float e : r.errorMap) CHECK(e == doctest::Approx(expected).epsilon(2e-4));
    // Symmetric in reference and test.
    CHECK(geri::computeFlip(flat(w, h, 1, 1, 1), flat(w, h, 0, 0, 0), w, h).mean == doctest::Approx(r.mean).epsilon(1e-6));
    // LDR clamps: 5 is white.
    CHECK(geri::computeFlip(flat(w, h, 0, 0, 0), flat(w, h, 5, 5, 5), w, h).mean == doctest::Approx(r.mean).epsilon(1e-6));
  }

  TEST_CASE("HDR-FLIP exposure range from the reference's maximum and median luminance") {
    // ACES (Narkowicz) on 0.6 x: t(x) = u (2.51 u + 0.03) / (u (2.43 u + 0.59) + 0.14), u = 0.6 x.
    // Solve t = 0.85 for u: (2.51 - 0.85 * 2.43) u^2 + (0.03 - 0.85 * 0.59) u - 0.85 * 0.14 = 0.
    const double qa = 2.51 - 0.85 * 2.43, qb = 0.03 - 0.85 * 0.59, qcc = -0.85 * 0.14;
    const double u = (-qb + std::sqrt(qb * qb - 4 * qa * qcc)) / (2 * qa);
    const double x85 = u / 0.6;
    CHECK(x85 == doctest::Approx(2.1188).epsilon(1e-3));
    CHECK(fi::acesInverse(0.85) == doctest::Approx(x85).epsilon(1e-9));
    CHECK(fi::acesToneMap(x85) == doctest::Approx(0.85).epsilon(1e-9));

    // Greys: luminance = value (0.2126 + 0.7152 + 0.0722 = 1). Max 6, median 1.
    const float greys[] = {0.25f, 1.0f, 3.0f, 6.0f, 0.5f};
    Rgb img;
    for (float g : greys) img.insert(img.end(), {g, g, g});
    const fi::ExposureRange range = fi::automaticExposureRange(img.data(), 5);
    CHECK(range.start == doctest::Approx(std::log2(x85 / 6.0)).epsilon(1e-5));
    CHECK(range.stop == doctest::Approx(std::log2(x85 / 1.0)).epsilon(1e-5));
    CHECK(fi::automaticExposureCount(range.start, range.stop) == 3);  // max(2, ceil(log2 6))
    CHECK(fi::automaticExposureCount(0.0, 0.5) == 2);

    geri::FlipOptions o;
    o.hdr = true;
    Rgb test = img;
    test[0] = 0.3f;
    const geri::FlipResult r = geri::computeFlip(img, test, 5, 1, o);
    CHECK(r.startExposure == doctest::Approx(range.start));
    CHECK(r.stopExposure == doctest::Approx(range.stop));
    CHECK(r.exposures == 3);
    REQUIRE(r.exposureMap.size() == 5);
    for (float e : r.exposureMap) CHECK((e == 0.0f || e == 0.5f || e == 1.0f));

    // Given exposures are used as given; only the missing one is computed.
    o.startExposure = -1.0;
    o.stopExposure = 2.5;
    o.exposures = 4;
    const geri::FlipResult given = geri::computeFlip(img, test, 5, 1, o);
    CHECK(given.startExposure == -1.0);
    CHECK(given.stopExposure == 2.5);
    CHECK(given.exposures == 4);
    o.stopExposure = NAN;
    o.exposures = 0;
    const geri::FlipResult half = geri::computeFlip(img, test, 5, 1, o);
    CHECK(half.startExposure == -1.0);
    CHECK(half.stopExposure == doctest::Approx(range.stop));
    CHECK(half.exposures == static_cast<int>(std::ceil(range.stop + 1.0)));
    o.startExposure = 3.0;
    o.stopExposure = 1.0;
    CHECK_THROWS_AS(geri::computeFlip(img, test, 5, 1, o), std::invalid_argument);

    // Median luminance 0 (mostly black): the median of the positive luminances is used.
    const float sparse[] = {0, 0, 0, 0, 0, 0.5f, 4.0f};
    Rgb dark;
    for (float g : sparse) dark.insert(dark.end(), {g, g, g});
    const fi::ExposureRange darkRange = fi::automaticExposureRange(dark.data(), 7);
    CHECK(darkRange.start == doctest::Approx(std::log2(x85 / 4.0)).epsilon(1e-5));
    CHECK(darkRange.stop == doctest::Approx(std::log2(x85 / 4.0)).epsilon(1e-5));  // upper median of {0.5, 4}
    // All black: no range.
    const fi::ExposureRange black = fi::automaticExposureRange(flat(3, 3, 0, 0, 0).data(), 9);
    CHECK(black.start == 0.0);
    CHECK(black.stop == 0.0);
  }

  TEST_CASE("HDR-FLIP takes the maximum over exposures") {
    const int w = 40, h = 32;
    Rgb ref = textured(w, h), test = textured(w, h);
    // Bright top half differs in the test; dark bottom half differs a little too.
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c) {
          const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 3 + static_cast<std::size_t>(c);
          const float s = y < h / 2 ? 20.0f : 0.05f;
          ref[i] *= s;
          test[i] = test[i] * s * (x % 5 == 0 ? 1.3f : 1.0f);
        }
    geri::FlipOptions o;
    o.hdr = true;
    const geri::FlipResult r = geri::computeFlip(ref, test, w, h, o);
    REQUIRE(r.exposures >= 2);
    const double step = (r.stopExposure - r.startExposure) / (r.exposures - 1);
    // Every single exposure (as an LDR evaluation of the tone-mapped images) is bounded by the HDR map.
    for (int i = 0; i < r.exposures; ++i) {
      const double scale = std::exp2(r.startExposure + i * step);
      auto toneMap = [&](const Rgb& img) {
        Rgb out(img.size());
        for (std::size_t k = 0; k < img.size(); ++k) out[k] = float(std::clamp(fi::acesToneMap(img[k] * scale), 0.0, 1.0));
        return out;
      };
      const geri::FlipResult one = geri::computeFlip(toneMap(ref), toneMap(test), w, h);
      for (std::size_t p = 0; p < one.errorMap.size(); ++p) CHECK(one.errorMap[p] <= r.errorMap[p] + 1e-4f);
    }
    // The bright differences are best seen at the short exposures, the dark ones at long ones.
    CHECK(r.exposureMap[static_cast<std::size_t>(2) * w + 5] < r.exposureMap[static_cast<std::size_t>(h - 3) * w + 5]);
  }

  TEST_CASE("invalid arguments throw") {
    const Rgb a = flat(4, 3, 0.5f, 0.5f, 0.5f);
    CHECK_THROWS_AS(geri::computeFlip(a, flat(3, 4, 0.5f, 0.5f, 0.5f), 4, 4), std::invalid_argument);
    CHECK_THROWS_AS(geri::computeFlip(a, flat(4, 2, 0.5f, 0.5f, 0.5f), 4, 3), std::invalid_argument);
    CHECK_THROWS_AS(geri::computeFlip(a, a, 4, 4), std::invalid_argument);
    CHECK_THROWS_AS(geri::computeFlip({}, {}, 0, 0), std::invalid_argument);
    CHECK_THROWS_AS(geri::computeFlip(a, a, 0, 3), std::invalid_argument);
    CHECK_THROWS_AS(geri::computeFlip(a, a, -4, -3), std::invalid_argument);
    geri::FlipOptions o;
    o.pixelsPerDegree = -1;
    CHECK_THROWS_AS(geri::computeFlip(a, a, 4, 3, o), std::invalid_argument);
    o = {};
    o.exposures = -2;
    o.hdr = true;
    CHECK_THROWS_AS(geri::computeFlip(a, a, 4, 3, o), std::invalid_argument);
    CHECK_NOTHROW(geri::computeFlip(a, a, 4, 3));
  }

  TEST_CASE("matches a direct double-precision evaluation with full 2D kernels") {
    // The formulas evaluated the slow way: non-separable 2D kernels normalised as 2D kernels,
    // double precision, libm cube roots and powers, clamp-to-edge borders.
    auto direct = [](const Rgb& refRgb, const Rgb& testRgb, int w, int h, double ppd) {
      const double pi = fi::kPi;
      auto at = [w, h](int x, int y) {
        return static_cast<std::size_t>(std::clamp(y, 0, h - 1)) * static_cast<std::size_t>(w) + static_cast<std::size_t>(std::clamp(x, 0, w - 1));
      };
      // CSF kernels: sum_i a_i sqrt(pi/b_i) exp(-pi^2 r^2 / b_i), r in degrees, radius 3 sigma of b = 0.04.
      const int R = static_cast<int>(std::ceil(3 * std::sqrt(0.04 / (2 * pi * pi)) * ppd));
      const double csf[3][4] = {{1, 0.0047, 0, 1e-5}, {1, 0.0053, 0, 1e-5}, {34.1, 0.04, 13.5, 0.025}};
      std::vector<double> K[3];
      for (int c = 0; c < 3; ++c) {
        double sum = 0;
        for (int dy = -R; dy <= R; ++dy)
          for (int dx = -R; dx <= R; ++dx) {
            const double r2 = (dx * dx + dy * dy) / (ppd * ppd);
            double v = 0;
            for (int i = 0; i < 2; ++i)
              if (csf[c][2 * i] != 0) v += csf[c][2 * i] * std::sqrt(pi / csf[c][2 * i + 1]) * std::exp(-pi * pi * r2 / csf[c][2 * i + 1]);
            K[c].push_back(v);
            sum += v;
          }
        for (double& v : K[c]) v /= sum;
      }
      // Feature kernels: sigma = 0.082 ppd / 2, radius 3 sigma; positive weights sum to 1, negative to -1.
      const double sigma = 0.5 * 0.082 * ppd;
      const int F = static_cast<int>(std::ceil(3 * sigma));
      std::vector<double> edgeK, pointK;
      double ep = 0, en = 0, pp = 0, pn = 0;
      for (int dy = -F; dy <= F; ++dy)
        for (int dx = -F; dx <= F; ++dx) {
          const double g = std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
          const double e = -dx * g, p = (dx * dx / (sigma * sigma) - 1) * g;
          edgeK.push_back(e);
          pointK.push_back(p);
          (e > 0 ? ep : en) += std::abs(e);
          (p > 0 ? pp : pn) += std::abs(p);
        }
      for (double& e : edgeK) e /= e > 0 ? ep : en;
      for (double& p : pointK) p /= p > 0 ? pp : pn;
      const double* M = fi::kNxyzFromRgb.m;
      const double* Mi = fi::kRgbFromNxyz.m;
      auto ycxcz = [&](const Rgb& img) {
        std::vector<std::array<double, 3>> out(img.size() / 3);
        for (std::size_t i = 0; i < out.size(); ++i) {
          double rgb[3], n[3];
          for (int c = 0; c < 3; ++c) rgb[c] = std::clamp(double(img[3 * i + static_cast<std::size_t>(c)]), 0.0, 1.0);
          for (int r = 0; r < 3; ++r) n[r] = M[3 * r] * rgb[0] + M[3 * r + 1] * rgb[1] + M[3 * r + 2] * rgb[2];
          out[i] = {116 * n[1] - 16, 500 * (n[0] - n[1]), 200 * (n[1] - n[2])};
        }
        return out;
      };
      const auto yR = ycxcz(refRgb), yT = ycxcz(testRgb);
      const double cmax = fi::maxColorDistance();
      std::vector<double> result(yR.size());
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          std::array<double, 3> lab[2];
          double edge[2], point[2];
          for (int img = 0; img < 2; ++img) {
            const auto& src = img == 0 ? yR : yT;
            double f[3] = {0, 0, 0};
            for (int c = 0; c < 3; ++c)
              for (int dy = -R; dy <= R; ++dy)
                for (int dx = -R; dx <= R; ++dx)
                  f[c] += K[c][static_cast<std::size_t>((dy + R) * (2 * R + 1) + dx + R)] * src[at(x + dx, y + dy)][static_cast<std::size_t>(c)];
            const double n[3] = {(f[0] + 16) / 116 + f[1] / 500, (f[0] + 16) / 116, (f[0] + 16) / 116 - f[2] / 200};
            std::array<double, 3> rgb;
            for (int r = 0; r < 3; ++r) rgb[static_cast<std::size_t>(r)] = std::clamp(Mi[3 * r] * n[0] + Mi[3 * r + 1] * n[1] + Mi[3 * r + 2] * n[2], 0.0, 1.0);
            lab[img] = fi::hunt(fi::rgbToLabExact(rgb));
            double ex = 0, ey = 0, px = 0, py = 0;
            for (int dy = -F; dy <= F; ++dy)
              for (int dx = -F; dx <= F; ++dx) {
                const std::size_t k = static_cast<std::size_t>((dy + F) * (2 * F + 1) + dx + F);
                const std::size_t kt = static_cast<std::size_t>((dx + F) * (2 * F + 1) + dy + F);  // transposed
                const double v = (src[at(x + dx, y + dy)][0] + 16) / 116;
                ex += edgeK[k] * v;
                ey += edgeK[kt] * v;
                px += pointK[k] * v;
                py += pointK[kt] * v;
              }
            edge[img] = std::hypot(ex, ey);
            point[img] = std::hypot(px, py);
          }
          double dc = std::pow(fi::hyab(lab[0], lab[1]), 0.7);
          dc = dc < 0.4 * cmax ? dc * 0.95 / (0.4 * cmax) : 0.95 + (dc - 0.4 * cmax) / (cmax - 0.4 * cmax) * 0.05;
          const double df = std::sqrt(std::max(std::abs(edge[0] - edge[1]), std::abs(point[0] - point[1])) / std::sqrt(2.0));
          result[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] = std::pow(dc, 1 - df);
        }
      return result;
    };

    struct Case {
      int w, h;
      double ppd;
    };
    // The 21 x 150 image is split into at least two bands (h / 64), so it also checks the seams.
    for (const Case c : {Case{37, 29, geri::defaultPixelsPerDegree()}, Case{37, 29, 12.0}, Case{37, 29, 31.5},
                         Case{21, 150, geri::defaultPixelsPerDegree()}}) {
      CAPTURE(c.w);
      CAPTURE(c.h);
      CAPTURE(c.ppd);
      const Rgb ref = textured(c.w, c.h);
      Rgb test = blur(ref, c.w, c.h, 0.8);
      std::mt19937 rng(99);
      std::uniform_real_distribution<float> u(-0.15f, 0.15f);
      for (std::size_t i = 0; i < test.size(); i += 7) test[i] = std::clamp(test[i] + u(rng), 0.0f, 1.0f);
      geri::FlipOptions o;
      o.pixelsPerDegree = c.ppd;
      const geri::FlipResult fast = geri::computeFlip(ref, test, c.w, c.h, o);
      const std::vector<double> slow = direct(ref, test, c.w, c.h, c.ppd);
      double maxDiff = 0, meanSlow = 0;
      for (std::size_t i = 0; i < slow.size(); ++i) {
        maxDiff = std::max(maxDiff, std::abs(slow[i] - double(fast.errorMap[i])));
        meanSlow += slow[i] / static_cast<double>(slow.size());
      }
      CHECK(maxDiff < 1e-4);
      CHECK(fast.mean == doctest::Approx(meanSlow).epsilon(1e-5));
    }
  }

  TEST_CASE("tiny images and other viewing distances") {
    // Images smaller than the filters (clamp to edge) and a 1x1 image.
    CHECK(geri::computeFlip(flat(1, 1, 0, 0, 0), flat(1, 1, 1, 1, 1), 1, 1).mean == doctest::Approx(0.967).epsilon(1e-3));
    const Rgb ref = textured(16, 16);
    const Rgb test = blur(ref, 16, 16, 1.0);
    geri::FlipOptions near, far;
    near.pixelsPerDegree = 20;
    far.pixelsPerDegree = 150;
    const double nearScore = geri::computeFlip(ref, test, 16, 16, near).mean;
    const double farScore = geri::computeFlip(ref, test, 16, 16, far).mean;
    // Seen from farther away (more pixels per degree) a 1-pixel blur is less visible.
    CHECK(farScore < nearScore);
  }
}
