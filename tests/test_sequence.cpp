// Animated scenes: the scene format's animation blocks against closed forms, sequences against
// single-frame renders, moving objects against the same objects placed still, and motion blur.
#include "geri/core/error.h"
#include "geri/renderer/render.h"
#include "geri/scene/frame.h"
#include "geri/scene/load_scene.h"
#include "scene_text.h"
#include "scratch_dir.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <sstream>

using namespace geri;

namespace {

Scene load(const std::string& text) { return test::loadText(text); }
std::string loadError(const std::string& text) { return test::loadTextError(text); }

void checkClose(const Vec3f& a, const Vec3f& b, float tolerance = 1e-5f) {
  CHECK(a.x == doctest::Approx(b.x).epsilon(tolerance));
  CHECK(a.y == doctest::Approx(b.y).epsilon(tolerance));
  CHECK(a.z == doctest::Approx(b.z).epsilon(tolerance));
}

// A small scene where everything that can move does.
const char* kAnimatedScene = R"({
  "render": {"width": 48, "height": 32, "spp": 2, "frames": {"start": 0, "end": 3, "fps": 4}},
  "camera": {"position": [0, 1, 6], "look_at": [0, 0, 0],
             "animation": {"fov_y": {"interpolation": "linear", "keys": [[0, 40], [1, 50]]},
                           "position": {"keys": [[0, [0, 1, 6]], [1, [1, 1.5, 5]]]}}},
  "materials": {"red": {"kd": [0.8, 0.2, 0.2], "animation": {"kd": {"keys": [[0, [0.8, 0.2, 0.2]], [1, [0.2, 0.2, 0.8]]]}}},
                "grey": {"kd": [0.6, 0.6, 0.6]}},
  "lights": [{"type": "point", "position": [3, 4, 5], "intensity": [30, 30, 30],
              "animation": {"position": {"keys": [[0, [3, 4, 5]], [1, [-3, 4, 5]]]}}}],
  "objects": [
    {"name": "floor", "shape": {"type": "plane", "size": 10}, "material": "grey", "transform": {"translate": [0, -1, 0]}},
    {"name": "ball", "shape": {"type": "sphere", "radius": 0.5}, "material": "red",
     "animation": {"translate": {"interpolation": "catmull-rom", "keys": [[0, [-2, 0, 0]], [0.5, [0, 0.5, 0]], [1, [2, 0, 0]]]}}},
    {"name": "crate", "shape": {"type": "box", "size": 0.8}, "material": "grey", "transform": {"translate": [0.5, 0, -1]},
     "animation": {"rotate": {"interpolation": "slerp", "keys": [[0, {"axis": [0, 1, 0], "angle": 0}],
                                                                  [1, {"axis": [1, 1, 0], "angle": 120}]]}}}
  ]
})";

bool identical(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height && a.channelNames == b.channelNames &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0;
}

// The first and last column of `row` where alpha is above zero (−1 if none).
std::pair<int, int> coveredSpan(const Image& image, int row) {
  int first = -1, last = -1;
  for (int x = 0; x < image.width; ++x) {
    if (image.pixels[(size_t(row) * size_t(image.width) + size_t(x)) * image.channelCount() + 3] > 0) {
      if (first < 0) first = x;
      last = x;
    }
  }
  return {first, last};
}

}  // namespace

TEST_SUITE("sequence") {

TEST_CASE("frame-number patterns") {
  CHECK(framePath("out/a.####.exr", 7) == "out/a.0007.exr");
  CHECK(framePath("out/a.##.exr", 123) == "out/a.123.exr");
  CHECK(framePath("out/a_%04d.exr", 42) == "out/a_0042.exr");
  CHECK(framePath("out/a_%d.exr", 42) == "out/a_42.exr");
  CHECK(framePath("out/a.exr", 42) == "out/a.exr");
  CHECK(!hasFramePattern("out/a.exr"));
  CHECK(!hasFramePattern("shots/#1/a.exr"));  // only the file name counts
  CHECK(framePath("shots/#1/a.#.exr", 5) == "shots/#1/a.5.exr");
  CHECK(hasFramePattern("a.%03d.exr"));
}

TEST_CASE("camera, light, material and object tracks at in-between times") {
  const Scene scene = load(kAnimatedScene);
  REQUIRE(scene.animated());
  CHECK(scene.render.frames.count() == 4);
  CHECK(frameTime(scene.render, 3) == doctest::Approx(0.75));
  const FrameState s = frameState(scene, 0.25);
  CHECK(s.camera.fovY == doctest::Approx(42.5));
  checkClose(s.camera.position, {0.25f, 1.125f, 5.75f});
  checkClose(s.lights[0].position, {1.5f, 4, 5});
  checkClose(s.materials[0].kd, {0.65f, 0.2f, 0.35f});
  checkClose(s.materials[0].ka, s.materials[0].kd);  // ka follows an animated kd
  checkClose(s.materials[1].kd, {0.6f, 0.6f, 0.6f});
  // Catmull-Rom through (-2,0,0) @0, (0,.5,0) @.5, (2,0,0) @1: at t = .25, with tangents
  // m0 = (2, 1, 0)·... one-sided: (v1 − v0)/.5 = (4, 1, 0); m1 = (v2 − v0)/1 = (4, 0, 0); h = .5, s = .5:
  // p = (p0 + p1)/2 + h·(m0 − m1)/8.
  const Vec3f ball = s.worldFromObject[1].applyToPoint(Vec3f(0.0f));
  checkClose(ball, {-1.0f, 0.25f + 0.5f * 1.0f / 8.0f, 0.0f});
  // The crate turns about (1,1,0)/√2 by 120°·t (slerp from identity has constant angular speed):
  // at t = .25 by 30°; its static translation stays.
  const Vec3f axis = normalize(Vec3f(1, 1, 0));
  const Vec3f p(0, 0, 1), q = s.worldFromObject[2].applyToPoint(p) - Vec3f(0.5f, 0, -1);
  const float c = std::cos(float(M_PI) / 6), sn = std::sin(float(M_PI) / 6);
  const Vec3f rodrigues = p * c + cross(axis, p) * sn + axis * (dot(axis, p) * (1 - c));
  checkClose(q, rodrigues);
  // Still objects keep their placement; after the last key, hold.
  checkClose(s.worldFromObject[0].applyToPoint(Vec3f(0.0f)), {0, -1, 0});
  checkClose(frameState(scene, 5.0).worldFromObject[1].applyToPoint(Vec3f(0.0f)), {2, 0, 0});
}

TEST_CASE("paths at constant speed, oriented by their frame or towards a target; cycling") {
  // A straight Bézier with uneven control points: the parameter runs unevenly, arc length evenly.
  const Scene scene = load(R"({"objects": [
    {"name": "a", "shape": {"type": "box"}, "material": "m",
     "animation": {"type": "path", "curve": "bezier", "points": [[0, 0, 0], [0.1, 0, 0], [0.2, 0, 0], [3, 0, 0]],
                   "t0": 1, "t1": 3, "orient": "frame", "extrapolation": "cycle"}},
    {"name": "b", "shape": {"type": "box"}, "material": "m",
     "animation": {"type": "path", "curve": "bspline", "points": [[0, 0, 0], [0, 0, 0], [4, 0, 0], [4, 0, 0]],
                   "t1": 2, "orient": {"look_at": [2, 5, 0]}}},
    {"name": "c", "shape": {"type": "box"}, "material": "m",
     "animation": {"translate": {"type": "path", "curve": "bezier", "points": [[1, 0, 0], [1, 0.5523, 0], [0.5523, 1, 0], [0, 1, 0]], "t1": 1},
                   "rotate": {"type": "follow_path"}}}],
    "materials": {"m": {}}})");
  const FrameState s = frameState(scene, 2.0);  // half-way along a
  checkClose(s.worldFromObject[0].applyToPoint(Vec3f(0.0f)), {1.5f, 0, 0}, 1e-4f);
  checkClose(s.worldFromObject[0].applyToVector(Vec3f(1, 0, 0)), {1, 0, 0}, 1e-4f);
  // Cycle: t = 4 is t = 2 again.
  checkClose(frameState(scene, 4.0).worldFromObject[0].applyToPoint(Vec3f(0.0f)), {1.5f, 0, 0}, 1e-4f);
  // Look-at: +x from the object towards the target.
  const Transform b = s.worldFromObject[1];
  const Vec3f origin = b.applyToPoint(Vec3f(0.0f));
  checkClose(normalize(b.applyToVector(Vec3f(1, 0, 0))), normalize(Vec3f(2, 5, 0) - origin), 1e-4f);
  // Follow-path on a quarter circle: +x along the direction of travel (by finite differences),
  // +y towards the centre.
  for (double t : {0.2, 0.5, 0.8}) {
    const Transform c = frameState(scene, t).worldFromObject[2];
    const Vec3f here = c.applyToPoint(Vec3f(0.0f));
    const Vec3f ahead = frameState(scene, t + 1e-4).worldFromObject[2].applyToPoint(Vec3f(0.0f));
    checkClose(normalize(c.applyToVector(Vec3f(1, 0, 0))), normalize(ahead - here), 1e-3f);
    CHECK(dot(c.applyToVector(Vec3f(0, 1, 0)), -here) > 0.99f * length(here));
  }
}

TEST_CASE("a camera on a path looking along it; light direction and intensity tracks") {
  const Scene scene = load(R"({
    "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0],
               "animation": {"position": {"type": "path", "curve": "bezier", "t1": 4,
                                          "points": [[0, 1, 5], [1, 1, 5], [2, 1, 5], [3, 1, 5]]},
                             "look_at": {"type": "along_path"}}},
    "lights": [{"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0], "intensity": [1, 1, 1],
                "animation": {"direction": {"keys": [[0, [0, -1, 0]], [1, [1, -1, 0]]]},
                              "intensity": {"interpolation": "step", "keys": [[0, [1, 1, 1]], [0.5, [5, 4, 3]]]}}}],
    "objects": []})");
  const FrameState s = frameState(scene, 1.0);
  checkClose(s.camera.position, {0.75f, 1, 5}, 1e-4f);
  checkClose(s.camera.lookAt - s.camera.position, {1, 0, 0}, 1e-4f);
  checkClose(s.lights[0].direction, normalize(Vec3f(1, -1, 0)));  // unit, whatever the keys' length
  checkClose(s.lights[0].intensity, {5, 4, 3});
  checkClose(frameState(scene, 0.49).lights[0].intensity, {1, 1, 1});
  CHECK(loadError(R"({"camera": {"animation": {"look_at": {"type": "along_path"}}}, "objects": []})")
            .find("\"along_path\" needs a \"position\" of type \"path\"") != std::string::npos);
}

TEST_CASE("spacetime motion: ends at rest, straight without gravity, arcs with it") {
  const Scene scene = load(R"({"objects": [
    {"name": "a", "shape": {"type": "sphere"}, "material": "m",
     "animation": {"type": "spacetime", "from": [0, 0, 0], "to": [4, 2, 0], "t0": 0, "t1": 2, "gravity": [0, 0, 0], "steps": 64}},
    {"name": "b", "shape": {"type": "sphere"}, "material": "m",
     "animation": {"type": "spacetime", "from": [0, 0, 0], "to": [4, 0, 0], "t1": 2, "steps": 64}}],
    "materials": {"m": {}}})");
  auto at = [&](size_t object, double t) { return frameState(scene, t).worldFromObject[object].applyToPoint(Vec3f(0.0f)); };
  checkClose(at(0, 0), {0, 0, 0});
  checkClose(at(0, 2), {4, 2, 0});
  for (double t : {0.3, 1.0, 1.7}) {
    const Vec3f p = at(0, t);
    CHECK(std::fabs(p.y - 0.5f * p.x) < 1e-4f);  // on the segment's line
    CHECK(p.z == doctest::Approx(0.0).epsilon(1e-6));
  }
  // Least ∫|f|² with rest at both ends and no gravity: x(t) is the cubic smoothstep,
  // 4·(3s² − 2s³), so at s = 1/4, 4·(3/16 − 2/64) = 0.625.
  CHECK(at(0, 0.5).x == doctest::Approx(0.625).epsilon(2e-3));
  // With rest at both ends the optimum solves x'''' = 0 whatever g (the Euler-Lagrange equation
  // of the integral of |x'' - g|^2), so gravity changes the thrust, not the path.
  CHECK(at(1, 0.5).x == doctest::Approx(0.625).epsilon(2e-3));
  CHECK(std::fabs(at(1, 1.0).y) < 1e-4f);
}

TEST_CASE("a quad light moves by its centre, its edges as they are") {
  const Scene scene = load(R"({
    "lights": [{"type": "quad", "corner": [-1, 4, -0.5], "edge1": [2, 0, 0], "edge2": [0, 0, 1], "intensity": [3, 3, 3],
                "animation": {"position": {"keys": [[0, [0, 4, 0]], [2, [4, 2, 0]]]}}}],
    "objects": []})");
  const Light at1 = frameState(scene, 1.0).lights[0];
  checkClose(at1.corner, {1, 3, -0.5f});  // centre (2, 3, 0) minus half of each edge
  checkClose(at1.edge1, {2, 0, 0});
  checkClose(at1.edge2, {0, 0, 1});
  CHECK(loadError(R"({"lights": [{"type": "directional", "direction": [0, -1, 0], "intensity": [1, 1, 1],
                                  "animation": {"position": {"keys": [[0, [0, 0, 0]]]}}}], "objects": []})")
            .find("only point, spot, sphere and quad lights have an animated \"position\"") != std::string::npos);
}

TEST_CASE("animation errors name the key and what is expected") {
  auto object = [](const std::string& animation) {
    return R"({"materials": {"m": {}}, "objects": [{"name": "a", "shape": {"type": "box"}, "material": "m", "animation": )" +
           animation + "}]}";
  };
  CHECK(loadError(object(R"({"translate": {"keys": [[1, [0, 0, 0]], [0.5, [1, 0, 0]]]}})"))
            .find("objects[0].animation.translate.keys[1][0]: key times must increase strictly") != std::string::npos);
  CHECK(loadError(object(R"({"translate": {"interpolation": "catmul-rom", "keys": [[0, [0, 0, 0]]]}})"))
            .find("did you mean \"catmull-rom\"") != std::string::npos);
  CHECK(loadError(object(R"({"translate": {"interpolation": "hermite", "keys": [[0, [0, 0, 0]], [1, [1, 0, 0]]]}})"))
            .find("hermite keys need their tangents") != std::string::npos);
  CHECK(loadError(object(R"({"rotate": {"type": "follow_path"}})")).find("\"follow_path\" needs a \"translate\" of type \"path\"") !=
        std::string::npos);
  CHECK(loadError(object(R"({"translate": {"keys": []}})")).find("at least one key") != std::string::npos);
  CHECK(loadError(object(R"({"type": "path", "curve": "bezier", "points": [[0, 0, 0], [1, 0, 0]], "t1": 1})"))
            .find("animation.points") != std::string::npos);
  CHECK(loadError(object(R"({"type": "path", "curve": "bspline", "points": [[0,0,0],[1,0,0],[2,0,0],[3,0,0]], "t0": 2, "t1": 1})"))
            .find("\"t1\" must be later than \"t0\"") != std::string::npos);
  CHECK(loadError(object(R"({"scale": {"keys": [[0, 2]]}})")).find("write a uniform scale s as [s, s, s]") != std::string::npos);
  CHECK(loadError(R"({"materials": {"m": {}}, "objects": [{"name": "a", "shape": {"type": "box"}, "material": "m",
      "transform": {"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}, "animation": {"translate": {"keys": [[0, [0,0,0]]]}}}]})")
            .find("placed by a \"matrix\" cannot be animated") != std::string::npos);
  CHECK(loadError(R"({"render": {"frames": {"start": 5, "end": 2}}, "objects": []})").find("render.frames: \"end\" comes before \"start\"") !=
        std::string::npos);
  CHECK(loadError(R"({"render": {"shutter": [0.5, 0.25]}, "objects": []})").find("the shutter closes before it opens") !=
        std::string::npos);
  CHECK(loadError(R"({"lights": [{"type": "point", "position": [0,1,0], "intensity": [1,1,1],
      "animation": {"direction": {"keys": [[0, [0,-1,0]]]}}}], "objects": []})")
            .find("only directional and spot lights have an animated \"direction\"") != std::string::npos);
  CHECK(loadError(R"({"camera": {"animation": {"fov_y": {"keys": [[0, 200]]}}}, "objects": []})")
            .find("camera.animation.fov_y.keys[0][1]: expected a field of view") != std::string::npos);
}

TEST_CASE("a sequence's frames equal the frames rendered alone, bit for bit") {
  const Scene scene = load(kAnimatedScene);
  std::vector<Image> sequence;
  {
    Renderer renderer(scene);
    for (int k = 0; k < 4; ++k) sequence.push_back(renderer.renderFrame(k));
  }
  for (int k : {2, 0, 3, 1}) {
    const Image alone = Renderer(scene).renderFrame(k);
    CHECK_MESSAGE(identical(sequence[size_t(k)], alone), "frame " << k);
  }
  // ... and the frames do differ: the test would notice a scene frozen at one moment.
  for (int k = 1; k < 4; ++k) CHECK(!identical(sequence[0], sequence[size_t(k)]));
  // A different thread count gives the same image.
  RenderOptions one;
  one.threads = 1;
  CHECK(identical(Renderer(scene, one).renderFrame(2), sequence[2]));
}

TEST_CASE("a moving object renders as the same object placed still at that moment") {
  const std::string moving = R"({
    "render": {"width": 64, "height": 48, "spp": 4},
    "camera": {"position": [0, 1, 4], "look_at": [0, 0, 0]},
    "materials": {"m": {"kd": [0.7, 0.6, 0.5], "ks": [0.3, 0.3, 0.3]}},
    "lights": [{"type": "point", "position": [2, 3, 4], "intensity": [20, 20, 20]}],
    "objects": [{"name": "crate", "shape": {"type": "box", "size": [1, 0.6, 0.8]}, "material": "m",
      "transform": {"scale": [1, 1.5, 1]},
      "animation": {"translate": {"keys": [[0, [0, 0, 0]], [1, [0.6, 0.2, -0.4]]]},
                    "rotate": {"keys": [[0, {"axis": [0, 1, 0], "angle": 0}], [1, {"axis": [1, 2, 0], "angle": 80}]]}}},
      {"name": "ball", "shape": {"type": "sphere", "radius": 0.3}, "material": "m",
       "animation": {"translate": {"keys": [[0, [-1, 0, 0]], [1, [-1, 1, 0]]]}, "scale": {"keys": [[0, [1, 1, 1]], [1, [2, 1, 1]]]}}}]
  })";
  const Scene animated = load(moving);
  const FrameState state = frameState(animated, 0.6);
  auto matrix = [](const Transform& t) {
    std::ostringstream s;
    s.precision(17);
    s << "[";
    for (int i = 0; i < 16; ++i) s << (i ? ", " : "") << t.rowMajor()[size_t(i)];
    return s.str() + "]";
  };
  const std::string still = R"({
    "render": {"width": 64, "height": 48, "spp": 4},
    "camera": {"position": [0, 1, 4], "look_at": [0, 0, 0]},
    "materials": {"m": {"kd": [0.7, 0.6, 0.5], "ks": [0.3, 0.3, 0.3]}},
    "lights": [{"type": "point", "position": [2, 3, 4], "intensity": [20, 20, 20]}],
    "objects": [{"name": "crate", "shape": {"type": "box", "size": [1, 0.6, 0.8]}, "material": "m",
                 "transform": {"matrix": )" + matrix(state.worldFromObject[0]) + R"(}},
                {"name": "ball", "shape": {"type": "sphere", "radius": 0.3}, "material": "m",
                 "transform": {"matrix": )" + matrix(state.worldFromObject[1]) + R"(}}]
  })";
  Scene movingScene = animated;
  movingScene.render.fps = 1;
  movingScene.render.shutterOpen = movingScene.render.shutterClose = 0.6f;  // the frame-0 shutter at t = 0.6
  const Image a = Renderer(movingScene).renderFrame(0);
  const Image b = render(load(still));
  double sum = 0;
  size_t differing = 0;
  const size_t pixels = size_t(a.width) * size_t(a.height);
  for (size_t p = 0; p < pixels; ++p) {
    for (int c = 0; c < 4; ++c) {
      const float d = std::fabs(a.pixels[p * 4 + size_t(c)] - b.pixels[p * 4 + size_t(c)]);
      sum += d;
      if (d > 0.05f) ++differing;
    }
  }
  MESSAGE("mean |difference| " << sum / double(pixels * 4) << ", " << differing << " channel values differ by > 0.05");
  CHECK(sum / double(pixels * 4) < 2e-3);
  CHECK(differing <= pixels / 100);
}

TEST_CASE("motion blur: a sphere crossing the frame streaks by velocity × shutter") {
  // A sphere of radius r moving along x at 6 units/s seen from distance D: over the shutter
  // [0.25, 0.75] of frame 0 at 1 fps its centre runs from x = −1.5 to 1.5, so the covered span of
  // the middle row runs between the silhouettes' outer edges, at image tangent
  // ±tan(atan(a/D) + asin(r/√(a² + D²))) for a = 1.5.
  const std::string scene = R"({
    "render": {"width": 400, "height": 100, "spp": 64, "frames": {"fps": 1}, "shutter": [0.25, 0.75]},
    "camera": {"position": [0, 0, 10], "look_at": [0, 0, 0], "fov_y": 30},
    "materials": {"m": {"kd": [0.8, 0.8, 0.8], "emission": [1, 1, 1]}},
    "objects": [{"name": "ball", "shape": {"type": "sphere", "radius": 0.5}, "material": "m",
                 "animation": {"translate": {"keys": [[0, [-3, 0, 0]], [1, [3, 0, 0]]]}}}]
  })";
  const double D = 10, r = 0.5, a = 1.5;
  const double pixelsPerTangent = 200.0 / (std::tan(15.0 * M_PI / 180.0) * 4.0);
  const double blurred = 2 * std::tan(std::atan(a / D) + std::asin(r / std::sqrt(a * a + D * D))) * pixelsPerTangent;
  const double sharp = 2 * std::tan(std::asin(r / D)) * pixelsPerTangent;

  const Image streak = render(load(scene));
  const auto [first, last] = coveredSpan(streak, 49);
  MESSAGE("streak " << last - first + 1 << " px, expected " << blurred);
  CHECK(std::fabs((last - first + 1) - blurred) <= 2.0);
  CHECK(std::fabs(0.5 * (first + last + 1) - 200.0) <= 1.0);  // centred: the motion is symmetric

  // With the shutter closed to an instant, the sphere at x = 0 is sharp.
  Scene instant = load(scene);
  instant.render.shutterOpen = instant.render.shutterClose = 0.5f;
  const auto [f2, l2] = coveredSpan(render(instant), 49);
  CHECK(std::fabs((l2 - f2 + 1) - sharp) <= 2.0);
  // The streak fades towards its ends: its coverage is less there than in the middle.
  const size_t w = size_t(streak.width);
  CHECK(streak.pixels[(49 * w + size_t(first) + 2) * 4 + 3] < streak.pixels[(49 * w + 200) * 4 + 3]);
}

}  // TEST_SUITE
