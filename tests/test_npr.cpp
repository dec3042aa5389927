// Non-photorealistic shading and feature lines, against closed forms: a sphere's silhouette is the
// circle of its projected radius, a cube's creases are its edges (hidden ones not drawn), a
// torus's suggestive contours lie where its exact radial curvature crosses zero, cel bands fall at
// the angles their thresholds give, and Gooch's tones at N·L = ±1 are the ramp's ends.
#include "feature_lines.h"
#include "gooch_shading.h"
#include "toon_shading.h"
#include "geri/core/image.h"
#include "geri/geometry/curvature.h"
#include "geri/renderer/camera.h"
#include "geri/renderer/render.h"

#include <doctest/doctest.h>

#include "scene_text.h"
#include "scratch_dir.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace geri;
using detail::FeatureLineKind;
using detail::FeatureLineSegment;

namespace {

constexpr float kPi = 3.14159265358979f;

// A UV sphere of radius r about the origin with exact (radial) normals.
TriangleMesh uvSphere(float r, int slices, int stacks) {
  TriangleMesh m;
  for (int j = 0; j <= stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      const float theta = kPi * float(j) / float(stacks), phi = 2 * kPi * float(i) / float(slices);
      const Vec3f n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      m.positions.push_back(r * n);
      m.normals.push_back(n);
    }
  for (int j = 0; j < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      const uint32_t a = uint32_t(j * slices + i), b = uint32_t(j * slices + (i + 1) % slices);
      const uint32_t c = a + uint32_t(slices), d = b + uint32_t(slices);
      if (j > 0) m.triangles.insert(m.triangles.end(), {a, c, b});
      if (j + 1 < stacks) m.triangles.insert(m.triangles.end(), {b, c, d});
    }
  return m;
}

// The torus ((R + r cos ψ) cos θ, (R + r cos ψ) sin θ, r sin ψ) about the z axis, with its exact
// normals and principal curvatures as the curvature op names them: k1 = 1/r along the tube's
// circle (dir1), k2 = cos ψ/(R + r cos ψ) along the parallel (dir2), outward normal.
struct Torus {
  float R = 1.0f, r = 0.4f;
  Vec3f point(float t, float s) const {
    return Vec3f((R + r * std::cos(s)) * std::cos(t), (R + r * std::cos(s)) * std::sin(t), r * std::sin(s));
  }
  Vec3f normal(float t, float s) const { return Vec3f(std::cos(s) * std::cos(t), std::cos(s) * std::sin(t), std::sin(s)); }
  Vec3f dir1(float t, float s) const { return Vec3f(-std::sin(s) * std::cos(t), -std::sin(s) * std::sin(t), std::cos(s)); }
  Vec3f dir2(float t, float) const { return Vec3f(-std::sin(t), std::cos(t), 0); }
  float k1() const { return 1 / r; }
  float k2(float s) const { return std::cos(s) / (R + r * std::cos(s)); }
  // κ_r = k1·cos²φ + k2·sin²φ for the view from `eye` (DeCarlo et al. 2003).
  float radial(float t, float s, const Vec3f& eye) const {
    const Vec3f p = point(t, s), n = normal(t, s);
    const Vec3f v = normalize(eye - p);
    const Vec3f w = v - dot(v, n) * n;
    const float c = dot(normalize(w), dir1(t, s));
    return k1() * c * c + k2(s) * (1 - c * c);
  }
  TriangleMesh mesh(int nt, int ns) const {
    TriangleMesh m;
    VertexAttribute a1{curvature_names::kK1, 1, {}}, a2{curvature_names::kK2, 1, {}};
    VertexAttribute d1{curvature_names::kDir1, 3, {}}, d2{curvature_names::kDir2, 3, {}};
    for (int i = 0; i < nt; ++i)
      for (int j = 0; j < ns; ++j) {
        const float t = 2 * kPi * float(i) / float(nt), s = 2 * kPi * float(j) / float(ns);
        m.positions.push_back(point(t, s));
        m.normals.push_back(normal(t, s));
        a1.values.push_back(k1());
        a2.values.push_back(k2(s));
        for (int k = 0; k < 3; ++k) d1.values.push_back(dir1(t, s)[k]), d2.values.push_back(dir2(t, s)[k]);
      }
    m.vertexAttributes = {a1, a2, d1, d2};
    for (int i = 0; i < nt; ++i)
      for (int j = 0; j < ns; ++j) {
        auto id = [&](int a, int b) { return uint32_t(((a + nt) % nt) * ns + (b + ns) % ns); };
        m.triangles.insert(m.triangles.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        m.triangles.insert(m.triangles.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    return m;
  }
};

float distanceToSegment(const Vec3f& p, const Vec3f& a, const Vec3f& b) {
  const Vec3f ab = b - a;
  const float l2 = dot(ab, ab);
  const float t = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0f, 1.0f) : 0.0f;
  return length(a + t * ab - p);
}

float luminance(const Image& im, int x, int y) { return (im.at(x, y, 0) + im.at(x, y, 1) + im.at(x, y, 2)) / 3; }

}  // namespace

TEST_SUITE("npr") {

TEST_CASE("a sphere's silhouette is the circle of its projected radius, within half a pixel") {
  const float r = 1.0f, distance = 5.0f, fovY = 30.0f;
  const int size = 200;
  Camera cam;
  cam.position = Vec3f(0, 0, distance);
  cam.fovY = fovY;
  const PerspectiveCamera camera(cam, size, size);
  // The visible rim subtends asin(r/D) from the eye; on the film, tan of that over tan(fov/2).
  const float expected = std::tan(std::asin(r / distance)) / std::tan(fovY * kPi / 360) * (size / 2.0f);
  FeatureLines lines;
  lines.silhouette.enabled = true;
  const std::vector<FeatureLineSegment> segments = detail::extractFeatureLines(uvSphere(r, 128, 64), lines, cam.position);
  REQUIRE(segments.size() >= 100);
  float worst = 0;
  for (const FeatureLineSegment& s : segments) {
    CHECK(s.kind == FeatureLineKind::Silhouette);
    for (const Vec3f& p : {s.a, s.b, 0.5f * (s.a + s.b)}) {
      float x, y;
      REQUIRE(camera.project(p, x, y));
      worst = std::max(worst, std::fabs(std::hypot(x - size / 2.0f, y - size / 2.0f) - expected));
    }
  }
  MESSAGE("projected radius " << expected << " px; largest deviation of the silhouette " << worst << " px");
  CHECK(worst < 0.5f);

}

TEST_CASE("a cube's creases are its twelve edges; drawn, the hidden ones are not") {
  // The box shape of side 2 about the origin.
  const Scene scene = test::loadText(R"({"version": 1,
    "render": {"width": 120, "height": 120, "spp": 4, "pixel_type": "float",
               "lines": {"crease": {"color": [1, 0, 0], "width": 3, "crease_angle": 30}}},
    "camera": {"position": [4, 3, 5], "look_at": [0, 0, 0], "fov_y": 40},
    "ambient": [1, 1, 1], "background": [0, 0, 0],
    "materials": {"white": {"kd": [1, 1, 1]}},
    "objects": [{"name": "cube", "material": "white", "shape": {"type": "box", "size": 2}}]})");
  const Object& cube = scene.objects[0];
  REQUIRE(cube.lines.crease.enabled);
  const auto segments = detail::extractFeatureLines(cube.mesh, cube.lines, scene.camera.position);
  REQUIRE(segments.size() == 12);
  for (const FeatureLineSegment& s : segments) {
    CHECK(s.kind == FeatureLineKind::Crease);
    // Both ends are corners (±1, ±1, ±1) and they differ in one coordinate: a cube edge.
    int differing = 0;
    for (int k = 0; k < 3; ++k) {
      CHECK(std::fabs(std::fabs(s.a[k]) - 1) < 1e-6f);
      CHECK(std::fabs(std::fabs(s.b[k]) - 1) < 1e-6f);
      differing += s.a[k] != s.b[k];
    }
    CHECK(differing == 1);
  }
  // In the image: the projected midpoint of each edge is red where the edge faces the camera
  // (both of its faces, or one, seen) and keeps the white face where it lies behind the cube.
  const Image image = render(scene);
  const PerspectiveCamera camera(scene.camera, 120, 120);
  int visibleChecked = 0, hiddenChecked = 0;
  for (const FeatureLineSegment& s : segments) {
    const Vec3f mid = 0.5f * (s.a + s.b);
    float x, y;
    REQUIRE(camera.project(mid, x, y));
    const int px = int(x), py = int(y);
    // The edge at −1 in all of the camera's positive directions is the one hidden behind the cube.
    // An edge is seen when one of its two faces is: the faces +x, +y, +z face the eye (4, 3, 5).
    int fixedPositive = 0;
    for (int k = 0; k < 3; ++k) fixedPositive += s.a[k] == s.b[k] && s.a[k] > 0;
    if (fixedPositive > 0) {
      CHECK(image.at(px, py, 0) > 0.9f);
      CHECK(image.at(px, py, 1) < 0.1f);
      ++visibleChecked;
      continue;
    }
    // A hidden edge: where its midpoint is clear of every visible edge's drawn width, the face
    // in front shows (white), no red line.
    float clearance = INFINITY;
    for (const FeatureLineSegment& v : segments) {
      int positive = 0;
      for (int k = 0; k < 3; ++k) positive += v.a[k] == v.b[k] && v.a[k] > 0;
      float ax, ay, bx, by;
      if (positive == 0 || !camera.project(v.a, ax, ay) || !camera.project(v.b, bx, by)) continue;
      clearance = std::min(clearance, distanceToSegment(Vec3f(x, y, 0), Vec3f(ax, ay, 0), Vec3f(bx, by, 0)));
    }
    if (clearance < 3) continue;
    CHECK(image.at(px, py, 1) > 0.9f);
    ++hiddenChecked;
  }
  CHECK(visibleChecked == 9);
  CHECK(hiddenChecked >= 2);
}

TEST_CASE("a torus seen from above has suggestive contours where its radial curvature crosses zero") {
  const Torus torus;
  const Vec3f eye(0, -3.0f, 3.0f);  // 45 degrees above the torus's plane
  FeatureLines lines;
  lines.suggestive.enabled = true;
  const int nt = 240, ns = 120;
  const auto segments = detail::extractFeatureLines(torus.mesh(nt, ns), lines, eye);
  REQUIRE(segments.size() > 20);
  // Every extracted point lies on the closed form's zero set: at the (θ, ψ) of its torus point,
  // |κ_r| is small next to k1 = 2.5, and κ_r grows along w.
  float worstRadial = 0;
  for (const FeatureLineSegment& s : segments) {
    const Vec3f p = 0.5f * (s.a + s.b);
    const float t = std::atan2(p.y, p.x);
    const float s2 = std::atan2(p.z, std::hypot(p.x, p.y) - torus.R);
    worstRadial = std::max(worstRadial, std::fabs(torus.radial(t, s2, eye)));
  }
  MESSAGE("largest |κ_r| at an extracted suggestive contour: " << worstRadial << " (k1 = " << torus.k1() << ")");
  CHECK(worstRadial < 0.05f * torus.k1());
  // And every zero the closed form gives (on each of 360 meridians, scanning ψ, where the surface
  // faces the eye and κ_r increases along w) has an extracted segment within two edge lengths.
  const float edge = 2 * kPi * (torus.R + torus.r) / float(nt) + 2 * kPi * torus.r / float(ns);
  int roots = 0, found = 0;
  for (int i = 0; i < 360; ++i) {
    const float t = 2 * kPi * (float(i) + 0.5f) / 360;
    for (int j = 0; j < 720; ++j) {
      float s0 = 2 * kPi * float(j) / 720, s1 = 2 * kPi * float(j + 1) / 720;
      float f0 = torus.radial(t, s0, eye), f1 = torus.radial(t, s1, eye);
      if ((f0 < 0) == (f1 < 0)) continue;
      for (int k = 0; k < 30; ++k) {
        const float m = 0.5f * (s0 + s1), fm = torus.radial(t, m, eye);
        if ((fm < 0) == (f0 < 0)) s0 = m, f0 = fm;
        else s1 = m;
      }
      const float s = 0.5f * (s0 + s1);
      const Vec3f p = torus.point(t, s), n = torus.normal(t, s);
      if (!(dot(n, eye - p) > 0.05f * length(eye - p))) continue;  // facing the eye, not at the contour
      Vec3f w = normalize(eye - p);
      w = normalize(w - dot(w, n) * n);
      // D_w κ_r by a central difference on the surface, stepping along w in (θ, ψ).
      const float h = 1e-3f;
      const float dt = dot(w, torus.dir2(t, s)) / (torus.R + torus.r * std::cos(s)), ds = dot(w, torus.dir1(t, s)) / torus.r;
      const float derivative = torus.radial(t + h * dt, s + h * ds, eye) - torus.radial(t - h * dt, s - h * ds, eye);
      if (!(derivative > 1e-4f)) continue;
      ++roots;
      float nearest = INFINITY;
      for (const FeatureLineSegment& seg : segments) nearest = std::min(nearest, distanceToSegment(p, seg.a, seg.b));
      if (nearest < 2 * edge) ++found;
    }
  }
  MESSAGE(found << " of the closed form's " << roots << " zeros on 360 meridians have an extracted contour within 2 edges");
  CHECK(roots > 20);
  CHECK(found == roots);
}

TEST_CASE("an elliptic cylinder's ridges are the lines of its largest curvature, at the major axis's ends") {
  // (a cos t, y, b sin t): k1 = ab/(a² sin² t + b² cos² t)^(3/2) along the ellipse, largest at
  // t = 0 and π (x = ±a), smallest at t = ±π/2 (which are not ridges); k2 = 0 along y, so no valleys.
  const float a = 1.0f, b = 0.5f;
  const int nt = 180, ny = 20;
  TriangleMesh m;
  VertexAttribute k1{curvature_names::kK1, 1, {}}, k2{curvature_names::kK2, 1, {}};
  VertexAttribute d1{curvature_names::kDir1, 3, {}}, d2{curvature_names::kDir2, 3, {}};
  for (int i = 0; i < nt; ++i)
    for (int j = 0; j <= ny; ++j) {
      const float t = 2 * kPi * float(i) / float(nt), y = -1 + 2 * float(j) / float(ny);
      m.positions.push_back(Vec3f(a * std::cos(t), y, b * std::sin(t)));
      m.normals.push_back(normalize(Vec3f(b * std::cos(t), 0, a * std::sin(t))));
      const float q = a * a * std::sin(t) * std::sin(t) + b * b * std::cos(t) * std::cos(t);
      k1.values.push_back(a * b / (q * std::sqrt(q)));
      k2.values.push_back(0);
      const Vec3f tangent = normalize(Vec3f(-a * std::sin(t), 0, b * std::cos(t)));
      for (int k = 0; k < 3; ++k) d1.values.push_back(tangent[k]), d2.values.push_back(Vec3f(0, 1, 0)[k]);
    }
  m.vertexAttributes = {k1, k2, d1, d2};
  auto id = [&](int i, int j) { return uint32_t((i % nt) * (ny + 1) + j); };
  for (int i = 0; i < nt; ++i)
    for (int j = 0; j < ny; ++j) {
      m.triangles.insert(m.triangles.end(), {id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      m.triangles.insert(m.triangles.end(), {id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  FeatureLines lines;
  lines.ridge.enabled = lines.valley.enabled = true;
  const auto segments = detail::extractFeatureLines(m, lines, Vec3f(0, 0, 10));
  float ridgeLength = 0, worstAngle = 0;
  for (const FeatureLineSegment& s : segments) {
    REQUIRE(s.kind == FeatureLineKind::Ridge);
    const Vec3f mid = 0.5f * (s.a + s.b);
    const float t = std::atan2(mid.z / b, mid.x / a);  // the parameter of the nearest ellipse point
    worstAngle = std::max(worstAngle, std::min(std::fabs(t), kPi - std::fabs(t)));
    ridgeLength += length(s.b - s.a);
  }
  MESSAGE("ridges: " << ridgeLength << " of the two lines' length 4, at most " << worstAngle * 180 / kPi
                     << " degrees of t from the major axis (grid step " << 360.0f / nt << ")");
  CHECK(worstAngle < 2 * 2 * kPi / nt);
  CHECK(ridgeLength > 0.95f * 4);
  CHECK(ridgeLength < 1.05f * 4);
}

TEST_CASE("cel bands of a sphere under one light fall at the angles of the band thresholds") {
  // A directional light from the camera: N·L = n_z on the sphere. Four bands: N·L ∈ [i/4,
  // (i + 1)/4) shows i/3, so the band edges lie at acos(i/4) from the light.
  const Scene scene = test::loadText(R"({"version": 1,
    "render": {"width": 64, "height": 64, "spp": 16, "pixel_type": "float"},
    "camera": {"position": [0, 0, 6], "look_at": [0, 0, 0], "fov_y": 25},
    "materials": {"cel": {"shading": "toon", "kd": [1, 1, 1], "bands": 4}},
    "lights": [{"type": "directional", "direction": [0, 0, -1], "intensity": [1, 1, 1]}],
    "objects": [{"name": "ball", "material": "cel", "shape": {"type": "sphere", "radius": 1}}]})");
  const Image image = render(scene);
  const PerspectiveCamera camera(scene.camera, 64, 64);
  // The band a film position sees: n_z of the ray's hit (−1 for a miss).
  auto bandAt = [&](float fx, float fy) {
    Vec3f o, d;
    camera.generateRay(fx, fy, o, d);
    const float b = dot(o, d), c = dot(o, o) - 1, disc = b * b - c;
    if (disc < 0) return -1;
    const Vec3f n = o + (-b - std::sqrt(disc)) * d;
    return std::min(int(std::floor(std::max(n.z, 0.0f) * 4)), 3);
  };
  int uniform = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const int band = bandAt(x + 0.001f, y + 0.001f);
      if (band < 0 || bandAt(x + 0.999f, y + 0.001f) != band || bandAt(x + 0.001f, y + 0.999f) != band ||
          bandAt(x + 0.999f, y + 0.999f) != band)
        continue;
      ++uniform;
      CHECK(image.at(x, y, 0) == doctest::Approx(float(band) / 3).epsilon(1e-5));
    }
  CHECK(uniform > 1000);
  // The model itself at the thresholds: acos(i/4) ± a little.
  Material m;
  m.toonBands = 4;
  for (int i = 1; i < 4; ++i) {
    CHECK(detail::toonDiffuse(m, std::cos(std::acos(float(i) / 4) + 1e-3f)).x == doctest::Approx(float(i - 1) / 3));
    CHECK(detail::toonDiffuse(m, std::cos(std::acos(float(i) / 4) - 1e-3f)).x == doctest::Approx(float(i) / 3));
  }
}

TEST_CASE("a toon ramp texture is read along u = max(N·L, 0), sRGB decoded") {
  // A 3 × 1 binary PPM: black, sRGB 128, white; pixel centres at u = 1/6, 1/2, 5/6.
  const test::ScratchDir dir;
  const std::string ramp = dir.write("ramp.ppm", std::string("P6\n3 1\n255\n") + std::string("\0\0\0\x80\x80\x80\xff\xff\xff", 9));
  const Scene scene = test::loadText(R"({"version": 1, "render": {"width": 8, "height": 8},
    "materials": {"cel": {"shading": "toon", "ramp_texture": ")" + ramp + R"("}},
    "objects": [{"name": "ball", "material": "cel", "shape": {"type": "sphere"}}]})");
  const Material& m = scene.materials[0];
  REQUIRE(m.toonRamp.size() == 3);
  const float mid = std::pow((128.0f / 255 + 0.055f) / 1.055f, 2.4f);  // sRGB to linear
  CHECK(m.toonRamp[1].x == doctest::Approx(mid));
  CHECK(detail::toonDiffuse(m, -0.5f).x == doctest::Approx(0));  // the unlit side: u = 0, clamped
  CHECK(detail::toonDiffuse(m, 0.1f).x == doctest::Approx(0));
  CHECK(detail::toonDiffuse(m, 0.5f).x == doctest::Approx(mid));
  CHECK(detail::toonDiffuse(m, 1.0f / 3).x == doctest::Approx(0.5f * mid));  // halfway between the first two centres
  CHECK(detail::toonDiffuse(m, 0.95f).x == doctest::Approx(1));
}

TEST_CASE("Gooch tones at N·L = ±1 are the ends of the cool-to-warm ramp") {
  Material m;
  m.kd = Vec3f(0.5f, 0.2f, 0.1f);
  m.goochCool = Vec3f(0, 0, 0.55f);
  m.goochWarm = Vec3f(0.3f, 0.3f, 0);
  m.goochAlpha = 0.25f;
  m.goochBeta = 0.5f;
  const Vec3f cool = m.goochCool + 0.25f * m.kd, warm = m.goochWarm + 0.5f * m.kd;
  for (int k = 0; k < 3; ++k) {
    CHECK(detail::goochTone(m, 1)[k] == doctest::Approx(warm[k]));
    CHECK(detail::goochTone(m, -1)[k] == doctest::Approx(cool[k]));
    CHECK(detail::goochTone(m, 0)[k] == doctest::Approx(0.5f * (warm[k] + cool[k])));
  }
  // Rendered: a light from the camera puts N·L ≈ 1 at the sphere's centre pixel, one from behind
  // N·L ≈ −1 (that side unshadowed, as Gooch's cool side is not a shadow).
  for (const float lightZ : {-1.0f, 1.0f}) {
    const Image image = render(test::loadText(R"({"version": 1,
      "render": {"width": 33, "height": 33, "spp": 4, "pixel_type": "float"},
      "camera": {"position": [0, 0, 6], "look_at": [0, 0, 0], "fov_y": 25},
      "materials": {"tech": {"shading": "gooch", "kd": [0.5, 0.2, 0.1], "cool": [0, 0, 0.55], "warm": [0.3, 0.3, 0],
                             "alpha": 0.25, "beta": 0.5}},
      "lights": [{"type": "directional", "direction": [0, 0, )" + std::to_string(lightZ) + R"(], "intensity": [1, 1, 1]}],
      "objects": [{"name": "ball", "material": "tech", "shape": {"type": "sphere", "radius": 1}}]})"));
    const Vec3f& expected = lightZ < 0 ? warm : cool;
    for (int k = 0; k < 3; ++k) CHECK(image.at(16, 16, k) == doctest::Approx(expected[k]).epsilon(2e-3));
  }
}

TEST_CASE("Gooch's highlight takes the tone's shadow ray: one per light sample, and is shadowed alike") {
  // A floor seen from above in every pixel, under one point light: each camera sample casts
  // exactly one shadow ray (N·L > 0 everywhere), with a highlight or without. A box above the
  // camera at x ∈ [0.15, 0.45], y ∈ [6.85, 7.15] shadows the floor about (1.8, 0, 0), whose ray to
  // the light crosses y = 7 at x = 1.8/8: there the highlight is gone, and the pixel is the ks = 0 one.
  auto scene = [](const std::string& ks) {
    return test::loadText(R"({"version": 1,
      "render": {"width": 40, "height": 30, "spp": 2, "pixel_type": "float"},
      "camera": {"position": [0, 6, 0.01], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov_y": 40},
      "materials": {"tech": {"shading": "gooch", "kd": [0.5, 0.5, 0.5], "cool": [0, 0, 0.55], "warm": [0.3, 0.3, 0],
                             "alpha": 0.25, "beta": 0.5)" + ks + R"(}},
      "lights": [{"type": "point", "position": [0, 8, 0], "intensity": [60, 60, 60]}],
      "objects": [{"name": "floor", "material": "tech", "shape": {"type": "plane", "size": 40}},
                  {"name": "blocker", "material": "tech", "shape": {"type": "box", "size": 0.3},
                   "transform": {"translate": [0.3, 7, 0]}}]})");
  };
  RenderStats dull, shiny;
  RenderOptions options;
  options.stats = &dull;
  const Scene matteScene = scene("");
  const Image matte = render(matteScene, options);
  options.stats = &shiny;
  const Image glossy = render(scene(R"(, "ks": [0.5, 0.5, 0.5], "shininess": 20)"), options);
  const size_t samples = 40 * 30 * 2;
  CHECK(dull.shadowRays == samples);
  CHECK(shiny.shadowRays == samples);
  const PerspectiveCamera camera(matteScene.camera, 40, 30);
  float cx, cy, sx, sy;
  REQUIRE(camera.project(Vec3f(0, 0, 0), cx, cy));
  REQUIRE(camera.project(Vec3f(1.8f, 0, 0), sx, sy));
  MESSAGE("highlight at pixel (" << int(cx) << ", " << int(cy) << "), shadow at (" << int(sx) << ", " << int(sy) << ")");
  CHECK(luminance(glossy, int(cx), int(cy)) > luminance(matte, int(cx), int(cy)) + 0.1f);
  for (int k = 0; k < 3; ++k) CHECK(glossy.at(int(sx), int(sy), k) == matte.at(int(sx), int(sy), k));
  float mx, my;  // the mirror image of the shadowed point about the light, which is lit
  REQUIRE(camera.project(Vec3f(-1.8f, 0, 0), mx, my));
  CHECK(luminance(matte, int(sx), int(sy)) < luminance(matte, int(mx), int(my)) - 0.05f);
}

TEST_CASE("lines needing curvature run the curvature op, and lines do not depend on the thread count") {
  const std::string text = R"({"version": 1,
    "render": {"width": 96, "height": 64, "spp": 2, "pixel_type": "float",
               "lines": {"silhouette": {"width": 2}, "suggestive": {"width": 1}, "ridge": {"color": [1, 0, 0]},
                         "valley": {"color": [0, 1, 0]}}},
    "camera": {"position": [0, 1.2, 4], "look_at": [0, 0.6, 0], "fov_y": 30},
    "ambient": [1, 1, 1], "background": [1, 1, 1],
    "materials": {"w": {"kd": [1, 1, 1]}},
    "objects": [{"name": "bunny", "material": "w", "mesh": ")" GERI_TEST_DATA_DIR R"(/meshes/bunny.off",
                 "transform": {"scale": 8, "translate": [0, -0.3, 0]}}]})";
  const Scene scene = test::loadText(text);
  REQUIRE(scene.geometryStages.size() == 1);
  CHECK(scene.geometryStages[0].report.op.find("curvature") == 0);
  CHECK(scene.geometryStages[0].report.details.find("added for the object's feature lines") != std::string::npos);
  RenderOptions one, four;
  one.threads = 1;
  four.threads = 4;
  const Image a = render(scene, one), b = render(scene, four);
  CHECK(a.pixels == b.pixels);
  int dark = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) dark += luminance(a, x, y) < 0.5f;
  CHECK(dark > 50);  // the lines are drawn
}

TEST_CASE("lines follow each frame's camera and placements, and crops assemble into the frame") {
  // Frame 24 (1 s) of a moving camera and box equals the still scene with both where they are then.
  auto text = [](const std::string& camera, const std::string& box) {
    return R"({"version": 1,
      "render": {"width": 64, "height": 48, "spp": 2, "pixel_type": "float", "frames": {"start": 0, "end": 24},
                 "lines": {"silhouette": {"width": 2}, "crease": {"color": [1, 0, 0], "width": 2}}},
      "camera": {"look_at": [0, 0, 0], "fov_y": 40, )" + camera + R"(},
      "ambient": [1, 1, 1], "background": [0, 0, 1],
      "materials": {"w": {"kd": [1, 1, 1]}},
      "objects": [{"name": "box", "material": "w", "shape": {"type": "box", "size": 1}, )" + box + "}]}";
  };
  const Scene moving = test::loadText(text(R"("position": [3, 2, 4], "animation": {"position": {"keys": [[0, [3, 2, 4]], [1, [-2, 3, 4]]]}})",
                                           R"("animation": {"translate": {"keys": [[0, [0, 0, 0]], [1, [0.4, 0, 0]]]}})"));
  const Scene still = test::loadText(text(R"("position": [-2, 3, 4])", R"("transform": {"translate": [0.4, 0, 0]})"));
  const Image atOne = Renderer(moving, {}).renderFrame(24);
  const Image stillImage = render(still);
  const Image atZero = Renderer(moving, {}).renderFrame(0);
  REQUIRE(atOne.pixels.size() == stillImage.pixels.size());
  size_t differing = 0, line = 0;
  for (size_t i = 0; i < atOne.pixels.size(); i += 4) {
    differing += std::fabs(atOne.pixels[i] - stillImage.pixels[i]) > 1e-4f;
    line += atOne.pixels[i] > 0.9f && atOne.pixels[i + 1] < 0.1f;  // red crease pixels
  }
  CHECK(differing == 0);
  CHECK(line > 20);
  CHECK(atZero.pixels != atOne.pixels);
  // The left and right halves as crops hold the frame's pixels, lines included, bit for bit.
  Scene left = still, right = still;
  left.render.crop.x1 = 0.5;
  right.render.crop.x0 = 0.5;
  const Image l = render(left), r = render(right);
  size_t mismatches = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 4; ++c) {
        const float crop = x < l.width ? l.at(x, y, c) : r.at(x - l.width, y, c);
        mismatches += crop != stillImage.at(x, y, c);
      }
  CHECK(mismatches == 0);
}

namespace {

// A scene on a black stage (nothing lit, black surfaces), so R is the lines' coverage: a camera at
// (0, 0, 5) looking down −z with a 30° field of view over 61 rows (the middle row's centres lie
// on the axis), frame 0 at 1 fps with the shutter `shutter`, and `objects`.
Scene blackStage(const std::string& shutter, const std::string& camera, const std::string& objects) {
  return test::loadText(R"({"version": 1,
    "render": {"width": 120, "height": 61, "spp": 1, "pixel_type": "float", "frames": {"fps": 1}, "shutter": )" + shutter + R"(},
    "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0], "fov_y": 30)" + camera + R"(},
    "ambient": [0, 0, 0], "background": [0, 0, 0],
    "materials": {"black": {"kd": [0, 0, 0]}},
    "objects": [)" + objects + "]}");
}

// Makes object `o` (loaded as a box) the UV sphere of radius r.
void makeSphere(Scene& scene, size_t o, float r) {
  Object& object = scene.objects[o];
  object.mesh = uvSphere(r, 128, 64);
  object.mesh.triangleMaterials.assign(object.mesh.triangleCount(), object.material);
}

constexpr double kStageDistance = 5, kStageWidth = 120, kStageRow = 30;
const double kStagePixelsPerTangent = 30.5 / std::tan(15 * M_PI / 180);  // half the height over tan(fov/2)

// The film x where the middle row crosses the silhouette of a sphere of radius r about (c, 0, 0):
// the tangents from the eye in the xz plane, at atan(c/D) ± asin(r/√(c² + D²)) from the axis
// (the silhouette, a conic symmetric about that row, is vertical there).
double silhouetteX(double c, double r, int side) {
  const double D = kStageDistance;
  return kStageWidth / 2 + std::tan(std::atan(c / D) + side * std::asin(r / std::sqrt(c * c + D * D))) * kStagePixelsPerTangent;
}

// A line of width w drawn at film x = xs covers pixel x of its row by clamp(w/2 + ½ − |x + ½ − xs|, 0, 1).
double lineCoverage(int x, double xs, double w) { return std::clamp(w / 2 + 0.5 - std::fabs(x + 0.5 - xs), 0.0, 1.0); }

}  // namespace

TEST_CASE("under motion blur a moving silhouette streaks over the range it sweeps, as its surface does") {
  // A sphere of radius r at constant speed from x = −½ to ½ across the shutter: each silhouette
  // sweeps its film x from silhouetteX(−½) to silhouetteX(½), so a pixel of the middle row is covered,
  // on average over the shutter, by ∫ coverage(x, xs(c(t))) dt: the fraction of the shutter the line
  // spends over it (about w over the sweep's length, in the middle of the streak). The two
  // silhouettes' streaks do not meet. Along the row, a vertical line of width w covers w pixels in
  // all at every moment, so each streak sums to w.
  const double r = 1.2, w = 2;
  const std::string ball = R"({"name": "ball", "material": "black", "shape": {"type": "box"},
    "lines": {"silhouette": {"color": [1, 1, 1], "width": 2}})";
  Scene moving = blackStage("[0, 1]", "", ball + R"(, "animation": {"translate": {"keys": [[0, [-0.5, 0, 0]], [1, [0.5, 0, 0]]]}}})");
  makeSphere(moving, 0, float(r));
  std::vector<double> expected(size_t(kStageWidth), 0.0);
  const int steps = 20000;
  for (int k = 0; k < steps; ++k) {
    const double c = -0.5 + (k + 0.5) / steps;
    for (int x = 0; x < int(kStageWidth); ++x)
      for (int side : {-1, 1}) expected[size_t(x)] += lineCoverage(x, silhouetteX(c, r, side), w) / steps;
  }
  const double sweep = silhouetteX(0.5, r, 1) - silhouetteX(-0.5, r, 1);
  auto compare = [&](const Image& image, const std::string& what) {
    double worst = 0, rightSum = 0, leftSum = 0, middle = 0;
    for (int x = 0; x < int(kStageWidth); ++x) {
      const double got = image.at(x, int(kStageRow), 0);
      worst = std::max(worst, std::fabs(got - expected[size_t(x)]));
      (x < kStageWidth / 2 ? leftSum : rightSum) += got;
      if (x == int(0.5 * (silhouetteX(-0.5, r, 1) + silhouetteX(0.5, r, 1)))) middle = got;
    }
    MESSAGE(what << ": largest |coverage − closed form| on the middle row " << worst << "; the streaks sum to "
                 << leftSum << " and " << rightSum << " px (w = " << w << "); mid-streak " << middle << ", w/sweep "
                 << w / sweep);
    CHECK(worst < 0.02);
    CHECK(std::fabs(leftSum - w) < 0.05);
    CHECK(std::fabs(rightSum - w) < 0.05);
  };
  RenderOptions one, three;
  one.threads = 1;
  three.threads = 3;
  const Image blurred = render(moving, one);
  compare(blurred, "moving sphere");
  CHECK(blurred.pixels == render(moving, three).pixels);  // whatever the thread count
  // Crops (cut through the renderer's 32-pixel tiles) hold the frame's pixels bit for bit.
  Scene left = moving, right = moving;
  left.render.crop.x1 = right.render.crop.x0 = 0.6;  // at pixel 72
  const Image l = render(left), rt = render(right);
  size_t mismatches = 0;
  for (int y = 0; y < blurred.height; ++y)
    for (int x = 0; x < blurred.width; ++x)
      for (int c = 0; c < 4; ++c) mismatches += (x < l.width ? l.at(x, y, c) : rt.at(x - l.width, y, c)) != blurred.at(x, y, c);
  CHECK(mismatches == 0);

  // The same relative motion by the camera (the sphere still, the camera from x = ½ to −½).
  Scene panning = blackStage("[0, 1]", R"(, "animation": {"position": {"keys": [[0, [0.5, 0, 5]], [1, [-0.5, 0, 5]]]},
                                                       "look_at": {"keys": [[0, [0.5, 0, 0]], [1, [-0.5, 0, 0]]]}})",
                             ball + "}");
  makeSphere(panning, 0, float(r));
  compare(render(panning), "moving camera");

  // Without blur (the shutter an instant at t = 0), the silhouette is where the sphere is then.
  Scene instant = moving;
  instant.render.shutterClose = 0;
  const Image sharp = render(instant);
  double worst = 0;
  for (int x = 0; x < int(kStageWidth); ++x) {
    const double got = sharp.at(x, int(kStageRow), 0);
    const double want = lineCoverage(x, silhouetteX(-0.5, r, 1), w) + lineCoverage(x, silhouetteX(-0.5, r, -1), w);
    worst = std::max(worst, std::fabs(got - want));
  }
  MESSAGE("without blur: largest |coverage − closed form| on the middle row " << worst);
  CHECK(worst < 0.03);
}

TEST_CASE("under motion blur a line is hidden for the share of the shutter an occluder passes in front of it") {
  // A still sphere of radius r with a silhouette 3 px wide, and a small exact sphere (radius ρ,
  // no lines) crossing, from y = −1 to 1 at constant speed and half a unit from the eye, the ray
  // to the silhouette point on the middle row: that ray lies in the xz plane, so the occluder's
  // centre passes it at distance |y| and hides it while |y| < ρ, a share ρ of the shutter. The
  // pixel on the silhouette, covered 1 by the line when it shows, is covered 1 − ρ on average,
  // and a little more: line points up to 2 px from it along the line cover it too, and their rays
  // pass the occluder up to 2 px × 0.0044 (a pixel's footprint half a unit from the eye) away,
  // which shortens the hidden stretch by up to 2 · 0.009 of the travel of 2.
  const double r = 1.2, rho = 0.3, D = kStageDistance;
  const double alpha = std::asin(r / D), zOccluder = 4.5, xOccluder = (D - zOccluder) * std::tan(alpha);
  auto scene = [&](const std::string& shutter) {
    const std::string x = std::to_string(xOccluder), z = std::to_string(zOccluder);
    Scene s = blackStage(shutter, "", R"({"name": "ball", "material": "black", "shape": {"type": "box"},
        "lines": {"silhouette": {"color": [1, 1, 1], "width": 3}}},
      {"name": "occluder", "material": "black", "shape": {"type": "sphere", "radius": )" + std::to_string(rho) + R"(},
       "animation": {"translate": {"keys": [[0, [)" + x + ", -1, " + z + "]], [1, [" + x + ", 1, " + z + "]]]}}}");
    makeSphere(s, 0, float(r));
    return s;
  };
  const int x = int(silhouetteX(0, r, 1));
  REQUIRE(lineCoverage(x, silhouetteX(0, r, 1), 3) == 1.0);
  const double blurred = render(scene("[0, 1]")).at(x, int(kStageRow), 0);
  MESSAGE("the silhouette pixel under a passing occluder: " << blurred << ", expected " << 1 - rho);
  CHECK(blurred > 1 - rho - 0.005);  // 0.005: the moments' quantum, 1/256
  CHECK(blurred < 1 - rho + 0.009 + 0.005);
  CHECK(render(scene("[0, 0]")).at(x, int(kStageRow), 0) > 0.99f);    // the occluder below the ray
  CHECK(render(scene("[0.5, 0.5]")).at(x, int(kStageRow), 0) < 0.01f);  // ... and on it
}

TEST_CASE("under motion blur still lines away from the motion are the still frame's, in crops too") {
  // A still sphere's silhouette on the left and a small sphere moving up on the right: where
  // nothing moves the lines are drawn once, as without blur, pixel for pixel; and crops that cut
  // the renderer's tiles elsewhere than the frame's hold the frame's pixels.
  auto scene = [](const std::string& shutter) {
    Scene s = blackStage(shutter, "", R"({"name": "ball", "material": "black", "shape": {"type": "box"},
        "lines": {"silhouette": {"color": [1, 1, 1], "width": 2}}},
      {"name": "mover", "material": "black", "shape": {"type": "sphere", "radius": 0.15},
       "animation": {"translate": {"keys": [[0, [0.6, -0.3, 0]], [1, [0.6, 0.3, 0]]]}}})");
    makeSphere(s, 0, 0.6f);
    for (Vec3f& p : s.objects[0].mesh.positions) p.x -= 1.2f;  // a still mesh is in world space
    return s;
  };
  const Scene blurredScene = scene("[0, 1]");
  const Image blurred = render(blurredScene), still = render(scene("[0, 0]"));
  size_t linePixels = 0, differing = 0;
  for (int y = 0; y < blurred.height; ++y)
    for (int x = 0; x < 50; ++x) {  // the still sphere's side: its silhouette spans x ≈ 19 to 46
      linePixels += still.at(x, y, 0) > 0.5f;
      for (int c = 0; c < 4; ++c) differing += blurred.at(x, y, c) != still.at(x, y, c);
    }
  CHECK(linePixels > 50);
  CHECK(differing == 0);
  for (const double cut : {0.3, 0.55}) {
    Scene left = blurredScene, right = blurredScene;
    left.render.crop.x1 = right.render.crop.x0 = cut;
    const Image l = render(left), r = render(right);
    size_t mismatches = 0;
    for (int y = 0; y < blurred.height; ++y)
      for (int x = 0; x < blurred.width; ++x)
        for (int c = 0; c < 4; ++c) mismatches += (x < l.width ? l.at(x, y, c) : r.at(x - l.width, y, c)) != blurred.at(x, y, c);
    CAPTURE(cut);
    CHECK(mismatches == 0);
  }
}

TEST_CASE("bad shading and line values are refused with their range") {
  auto scene = [](const std::string& material, const std::string& lines) {
    return R"({"version": 1, "render": {"width": 8, "height": 8)" + lines + R"(},
      "materials": {"m": )" + material + R"(},
      "objects": [{"name": "b", "material": "m", "shape": {"type": "box", "size": 1}}]})";
  };
  CHECK(test::loadTextError(scene(R"({"shading": "toon", "bands": 1})", "")).find("value 1 is out of range; expected 2 to 256") !=
        std::string::npos);
  CHECK(test::loadTextError(scene(R"({"shading": "cartoon"})", "")).find(R"(unknown shading model "cartoon")") != std::string::npos);
  CHECK(test::loadTextError(scene(R"({"bands": 3})", "")).find(R"("bands" belongs to a material with "shading": "toon")") !=
        std::string::npos);
  CHECK(test::loadTextError(scene(R"({"shading": "gooch", "alpha": 2})", "")).find("value 2 is out of range; expected 0 to 1") !=
        std::string::npos);
  CHECK(test::loadTextError(scene("{}", R"(, "lines": {"crease": {"crease_angle": 200}})"))
            .find("value 200 is out of range; expected 0 to 180") != std::string::npos);
  CHECK(test::loadTextError(scene("{}", R"(, "lines": {"silhouette": {"width": 0}})"))
            .find("value 0 is out of range; expected 0.1 to 64") != std::string::npos);
  CHECK(test::loadTextError(scene("{}", R"(, "lines": {"contour": {}})")).find("contour") != std::string::npos);
}

}
