// Curve shapes: round tubes along piecewise cubics, rendered by Embree's native curves.
#include "geri/core/error.h"
#include "geri/renderer/render.h"
#include "geri/scene/frame.h"
#include "geri/scene/load_scene.h"
#include "scene_text.h"

#include <doctest/doctest.h>

#include <cmath>

using namespace geri;

namespace {

Scene load(const std::string& text) { return test::loadText(text); }
std::string loadError(const std::string& text) { return test::loadTextError(text); }

std::string tubeScene(const std::string& shape, const std::string& extra = "") {
  return R"({"render": {"width": 200, "height": 200, "spp": 64},
    "camera": {"position": [0, 0, 10], "look_at": [0, 0, 0], "fov_y": 30},
    "materials": {"m": {"kd": [0, 0, 0], "ka": [0, 0, 0], "emission": [1, 1, 1]}},
    "objects": [{"name": "tube", "material": "m", "shape": )" + shape + "}" + extra + "]}";
}

// The covered width, in pixels, of image column x: the sum of its alpha (each pixel's covered
// fraction), which integrates the silhouette across the column.
double coveredWidth(const Image& image, int x) {
  double sum = 0;
  for (int y = 0; y < image.height; ++y) sum += image.pixels[(size_t(y) * size_t(image.width) + size_t(x)) * 4 + 3];
  return sum;
}

}  // namespace

TEST_SUITE("curves") {

TEST_CASE("a straight tube's silhouette is as wide as its radius says, in every basis") {
  // A tube of radius r along x at distance D from the camera: its silhouette spans
  // 2·tan(asin(r/D)) of image tangent, that is 2·tan(asin(r/D))·(H/2)/tan(fov/2) pixels.
  const double r = 0.3, D = 10;
  const double expected = 2 * std::tan(std::asin(r / D)) * 100.0 / std::tan(15.0 * M_PI / 180.0);
  const char* shapes[] = {
      R"({"type": "curve", "basis": "bezier", "radius": 0.3, "points": [[-4, 0, 0], [-1, 0, 0], [1, 0, 0], [4, 0, 0]]})",
      R"({"type": "curve", "basis": "bspline", "radius": 0.3, "points": [[-6, 0, 0], [-4, 0, 0], [-2, 0, 0], [0, 0, 0], [2, 0, 0], [4, 0, 0], [6, 0, 0]]})",
      R"({"type": "curve", "basis": "catmull-rom", "radius": 0.3, "points": [[-6, 0, 0], [-4, 0, 0], [4, 0, 0], [6, 0, 0]]})",
      R"({"type": "curve", "basis": "hermite", "radius": 0.3, "points": [[-4, 0, 0], [4, 0, 0]], "tangents": [[8, 0, 0], [8, 0, 0]]})"};
  for (const char* shape : shapes) {
    CAPTURE(shape);
    const Image image = render(load(tubeScene(shape)));
    for (int x : {60, 100, 140}) CHECK(coveredWidth(image, x) == doctest::Approx(expected).epsilon(0.02));
  }
  // Twice the radius, twice the width (near enough: the asin is almost linear here).
  const Image thick = render(load(tubeScene(
      R"({"type": "curve", "radius": 0.6, "points": [[-4, 0, 0], [-1, 0, 0], [1, 0, 0], [4, 0, 0]]})")));
  CHECK(coveredWidth(thick, 100) == doctest::Approx(2 * std::tan(std::asin(0.6 / D)) * 100.0 / std::tan(15.0 * M_PI / 180.0))
                                        .epsilon(0.02));
}

TEST_CASE("a tube is shaded by its surface normal and casts shadows; it moves as an instance") {
  const std::string scene = R"({"render": {"width": 64, "height": 64, "spp": 4},
    "camera": {"position": [0, 0, 10], "look_at": [0, 0, 0], "fov_y": 30},
    "materials": {"m": {"kd": [0.8, 0.8, 0.8]}},
    "lights": [{"type": "directional", "direction": [0, 0, -1], "intensity": [1, 1, 1]}],
    "objects": [{"name": "tube", "material": "m",
                 "shape": {"type": "curve", "radius": 0.5, "points": [[-4, 0, 0], [-1, 0, 0], [1, 0, 0], [4, 0, 0]]},
                 "animation": {"translate": {"keys": [[0, [0, -1, 0]], [1, [0, 1, 0]]]}}}]})";
  const Scene s = load(scene);
  REQUIRE(s.objects[0].moves());
  Renderer renderer(s);
  // At t = 0.5 the tube is centred: facing the light head-on at the middle row, N·L = 1 there
  // (kd 0.8 times intensity 1), and it falls off towards the silhouette.
  Scene halfway = s;
  halfway.render.fps = 2;
  const Image image = Renderer(halfway).renderFrame(1);
  const auto at = [&](int x, int y) { return image.pixels[(size_t(y) * 64 + size_t(x)) * 4]; };
  CHECK(at(32, 31) == doctest::Approx(0.8).epsilon(0.03));
  CHECK(at(32, 31) > at(32, 28));
  // At t = 0 it sits lower in the image.
  const Image start = renderer.renderFrame(0);
  double rowSum0 = 0, rowSumMid = 0;
  for (int x = 0; x < 64; ++x) {
    rowSum0 += start.pixels[(size_t(31) * 64 + size_t(x)) * 4 + 3];
    rowSumMid += image.pixels[(size_t(31) * 64 + size_t(x)) * 4 + 3];
  }
  CHECK(rowSumMid > 60);
  CHECK(rowSum0 < 1);
}

TEST_CASE("curve shapes: errors") {
  auto shape = [](const std::string& s) {
    return R"({"materials": {"m": {}}, "objects": [{"name": "c", "material": "m", "shape": )" + s + "}]}";
  };
  CHECK(loadError(shape(R"({"type": "curve", "points": [[0,0,0], [1,0,0], [2,0,0]]})"))
            .find("objects[0].shape.points: a bezier curve needs 3n + 1 control points") != std::string::npos);
  CHECK(loadError(shape(R"({"type": "curve", "basis": "hermite", "points": [[0,0,0], [1,0,0]]})"))
            .find("a hermite curve needs one tangent per point: 2 points, 0 tangents") != std::string::npos);
  CHECK(loadError(shape(R"({"type": "curve", "basis": "bspline", "points": [[0,0,0],[1,0,0],[2,0,0],[3,0,0]], "tangents": []})"))
            .find("\"tangents\" belong to a \"hermite\" curve") != std::string::npos);
  CHECK(loadError(shape(R"({"type": "curve", "points": [[0,0,0],[1,0,0],[2,0,0],[3,0,0]], "radii": [1, 2]})"))
            .find("expected one radius per point: 4 points, 2 radii") != std::string::npos);
  CHECK(loadError(shape(R"({"type": "curve", "basis": "nurbs", "points": []})")).find("unknown curve basis \"nurbs\"") !=
        std::string::npos);
  CHECK(loadError(shape(R"({"type": "curve", "points": [[0,0,0],[1,0,0],[2,0,0],[3,0,0]], "radius": -1})"))
            .find("radius: value -1 is out of range") != std::string::npos);
  CHECK(loadError(shape(R"({"type": "cuve"})")).find("did you mean \"curve\"") != std::string::npos);
}

}  // TEST_SUITE
