#include "geri/renderer/lights.h"
#include "geri/renderer/phong.h"

#include <doctest/doctest.h>

#include <cmath>

using namespace geri;

TEST_SUITE("phong") {
  TEST_CASE("diffuse and specular terms against hand-computed values") {
    Material m;
    m.kd = {0.5f, 0.25f, 0.0f};
    m.ks = {0.25f, 0.25f, 0.25f};
    m.shininess = 2;
    const Vec3f n(0, 0, 1), v(0, 0, 1);
    const Vec3f l = normalize(Vec3f(1, 0, 1));
    // N·L = 1/√2; R = (−1/√2, 0, 1/√2); V·R = 1/√2, squared: 1/2.
    const Vec3f r = phongDirect(m, n, l, v, Vec3f(2.0f));
    CHECK(r.x == doctest::Approx((0.5 / std::sqrt(2.0) + 0.25 * 0.5) * 2));
    CHECK(r.y == doctest::Approx((0.25 / std::sqrt(2.0) + 0.25 * 0.5) * 2));
    CHECK(r.z == doctest::Approx(0.25 * 0.5 * 2));
  }

  TEST_CASE("no light term where N·L <= 0, even where V·R > 0") {
    Material m;
    m.ks = Vec3f(1.0f);
    m.shininess = 1;
    const Vec3f n(0, 0, 1);
    const Vec3f l = normalize(Vec3f(1, 0, -0.01f));
    const Vec3f v = normalize(Vec3f(-1, 0, 0.01f));
    CHECK(phongDirect(m, n, l, v, Vec3f(1.0f)) == Vec3f(0.0f));
    CHECK(phongDirect(m, n, Vec3f(1, 0, 0), v, Vec3f(1.0f)) == Vec3f(0.0f));
  }

  TEST_CASE("emission and ambient") {
    Material m;
    m.ka = {0.5f, 1, 0};
    m.emission = {1, 2, 3};
    const Vec3f e = phongEmissionAmbient(m, {0.2f, 0.2f, 0.2f});
    CHECK(e.x == doctest::Approx(1.1));
    CHECK(e.y == doctest::Approx(2.2));
    CHECK(e.z == doctest::Approx(3.0));
  }

  TEST_CASE("inverse-square falloff; directional lights do not fall off") {
    Light point;
    point.type = LightType::Point;
    point.position = {0, 4, 0};
    point.intensity = {8, 8, 8};
    const LightSample s = sampleLight(point, {0, 2, 0});
    CHECK(s.distance == doctest::Approx(2));
    CHECK(s.intensity.x == doctest::Approx(2));
    CHECK(s.toLight.y == doctest::Approx(1));
    Light sun;
    sun.type = LightType::Directional;
    sun.direction = normalize(Vec3f(0, -1, -1));
    sun.intensity = {3, 3, 3};
    const LightSample d = sampleLight(sun, {100, 100, 100});
    CHECK(std::isinf(d.distance));
    CHECK(d.intensity.x == doctest::Approx(3));
    CHECK(d.toLight.z == doctest::Approx(1 / std::sqrt(2.0)));
  }

  TEST_CASE("spot cone: full inside, zero outside, smoothstep between") {
    Light spot;
    spot.type = LightType::Spot;
    spot.position = {0, 1, 0};
    spot.direction = {0, -1, 0};
    spot.intensity = {1, 1, 1};
    spot.innerAngle = 20;
    spot.outerAngle = 40;
    auto at = [&](double degrees) {
      const double a = degrees * M_PI / 180;
      const Vec3f p(float(std::sin(a)), float(1 - std::cos(a)), 0);  // unit distance from the light
      return sampleLight(spot, p).intensity.x;
    };
    CHECK(at(0) == doctest::Approx(1));
    CHECK(at(19.9) == doctest::Approx(1));
    CHECK(at(40.1) == 0);
    const double c = std::cos(30 * M_PI / 180), ci = std::cos(20 * M_PI / 180), co = std::cos(40 * M_PI / 180);
    const double t = (c - co) / (ci - co);
    CHECK(at(30) == doctest::Approx(t * t * (3 - 2 * t)).epsilon(1e-4));
  }

  TEST_CASE("area light samples average to the closed-form irradiance") {
    // The mean over a stratified grid of (u, v) of (N·L)·I_L is the irradiance E.
    auto irradiance = [](const Light& light, const Vec3f& p, const Vec3f& n) {
      constexpr int kGrid = 256;
      double sum = 0;
      for (int j = 0; j < kGrid; ++j)
        for (int i = 0; i < kGrid; ++i) {
          const LightSample s = sampleAreaLight(light, p, (i + 0.5f) / kGrid, (j + 0.5f) / kGrid);
          sum += std::max(0.0f, dot(n, s.toLight)) * s.intensity.x;
        }
      return sum / (kGrid * kGrid);
    };
    // A sphere of radiance L, radius R at distance d above a facing point: E = π L (R/d)².
    Light sphere;
    sphere.type = LightType::Sphere;
    sphere.position = {0, 4, 0};
    sphere.radius = 1.5f;
    sphere.intensity = Vec3f(2.0f);
    CHECK(irradiance(sphere, {0, 0, 0}, {0, 1, 0}) == doctest::Approx(M_PI * 2 * (1.5 / 4) * (1.5 / 4)).epsilon(1e-4));
    // The sample points lie on the sphere.
    const LightSample on = sampleAreaLight(sphere, {0, 0, 0}, 0.3f, 0.7f);
    CHECK(length(Vec3f(0, 0, 0) + on.toLight * on.distance - sphere.position) == doctest::Approx(1.5).epsilon(1e-5));
    CHECK(sampleAreaLight(sphere, {0, 4.5f, 0}, 0.5f, 0.5f).intensity.x == 0);  // inside
    // A square of side 2a at height H centred above the point: E = 4 L A/√(1+A²) atan(A/√(1+A²)),
    // A = a/H (the configuration factor of a rectangle from a parallel differential area).
    Light quad;
    quad.type = LightType::Quad;
    quad.corner = {-0.5f, 2, -0.5f};
    quad.edge1 = {1, 0, 0};
    quad.edge2 = {0, 0, 1};
    quad.intensity = Vec3f(3.0f);
    const double A = 0.5 / 2, q = A / std::sqrt(1 + A * A);
    CHECK(irradiance(quad, {0, 0, 0}, {0, 1, 0}) == doctest::Approx(4 * 3 * q * std::atan(q)).epsilon(1e-4));
    // It emits to the side edge1 × edge2 points to only.
    CHECK(sampleAreaLight(quad, {0, 3, 0}, 0.5f, 0.5f).intensity.x == 0);
  }
}
