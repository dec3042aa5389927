// Textures through the renderer and imageio's OpenImageIO sampler: orientation, sRGB decoding,
// wrap modes, and filtering that keeps a receding checkerboard from aliasing.
#include "geri/core/error.h"
#include "geri/geometry/mesh_ops.h"
#include "geri/geometry/shapes.h"
#include "geri/imageio/image_io.h"
#include "geri/imageio/textures.h"
#include "geri/renderer/camera.h"
#include "geri/renderer/render.h"
#include "geri/scene/load_scene.h"

#include "scratch_dir.h"

#include <doctest/doctest.h>

#include <cmath>

using namespace geri;

namespace {

// An 8-bit PNG of `checks`×`checks` black and white squares, `size` pixels wide; white at the
// top-left square.
std::string writeChecker(const test::ScratchDir& dir, int size, int checks) {
  Image img;
  img.width = img.height = size;
  img.channelNames = {"R", "G", "B"};
  img.pixels.resize(size_t(size) * size_t(size) * 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float v = ((x * checks / size) + (y * checks / size)) % 2 == 0 ? 1.0f : 0.0f;
      for (int c = 0; c < 3; ++c) img.pixels[(size_t(y) * size_t(size) + size_t(x)) * 3 + size_t(c)] = v;
    }
  const std::string path = dir.path("checker.png");
  writeDisplayImage(img, path);
  return path;
}

// A floor y = 0 of side 400 whose UVs repeat the texture every `period` units, lit by ambient
// light only, so a pixel's value is the texture's linear value filtered over its footprint.
Scene floorScene(const std::string& texture, float period, int spp) {
  Scene s;
  s.render.width = 160;
  s.render.height = 120;
  s.render.spp = spp;
  s.camera.position = {0, 1, 0};
  s.camera.lookAt = {0, 0.75f, -10};
  s.camera.fovY = 40;
  s.ambient = Vec3f(1.0f);
  s.textures = {{texture, true, TextureWrap::Repeat}};
  Material m;
  m.kd = m.ka = Vec3f(1.0f);
  m.kdTexture = 0;
  s.materials = {m};
  Object floor;
  floor.mesh = toTriangleMesh(makePlane(400));
  for (Vec2f& uv : floor.mesh.uvs) uv = (400.0f / period) * uv;
  floor.mesh.triangleMaterials.assign(floor.mesh.triangleCount(), 0);
  floor.material = 0;
  s.objects.push_back(std::move(floor));
  return s;
}

}  // namespace

TEST_SUITE("textures") {
  TEST_CASE("a receding checkerboard: sharp near the camera, its box-filtered average far away") {
    const test::ScratchDir dir;
    const int checks = 8;
    const float period = 2;  // one texture tile per 2 units: squares of 0.25
    const std::string checker = writeChecker(dir, 256, checks);
    // One sample per pixel: only the texture filter can average the far squares.
    const Scene scene = floorScene(checker, period, 1);
    const ImageTextures textures(scene.textures, dir.path("cache"));
    RenderOptions options;
    options.textures = &textures;
    const Image image = render(scene, options);
    if (getenv("DUMP")) writePreview(image, "/tmp/tex.png");
    const PerspectiveCamera camera(scene.camera, scene.render.width, scene.render.height);

    // Near: where a pixel's whole footprint lies inside one square, the value is that square's
    // (white 1, black 0 after sRGB decoding), found here from the pixel's floor point.
    int nearPixels = 0;
    double nearError = 0;
    // Far: where a pixel spans a whole tile or more (64 squares or more along the view), the
    // box-filtered average of the texture, 0.5.
    int farPixels = 0;
    double farMean = 0, farWorst = 0;
    for (int y = 0; y < scene.render.height; ++y)
      for (int x = 0; x < scene.render.width; ++x) {
        Vec3f o, d, o1, d1;
        camera.generateRay(x + 0.5f, y + 0.5f, o, d);
        if (!(d.y < 0)) continue;
        const float t = -o.y / d.y;
        const Vec3f p = o + t * d;
        camera.generateRay(x + 1.5f, y + 1.5f, o1, d1);
        if (!(d1.y < 0)) continue;
        const Vec3f p1 = o1 + (-o1.y / d1.y) * d1;
        const float footprint = std::fmax(std::fabs(p1.x - p.x), std::fabs(p1.z - p.z));  // floor units per pixel
        const float square = period / float(checks);
        const float got = image.at(x, y, 0);
        if (footprint < 0.3f * square) {
          // UV of p (makePlane: u with x, v with z, from the corner (−200, −200)), then the
          // texture coordinates the renderer uses, s = u and t = 1 − v.
          const float u = (p.x + 200) / period, v = (p.z + 200) / period;
          const float s = u - std::floor(u), tt = (1 - v) - std::floor(1 - v);
          const float fs = s * checks, ft = tt * checks;
          const float edge = std::fmin(std::fmin(fs - std::floor(fs), std::ceil(fs) - fs),
                                       std::fmin(ft - std::floor(ft), std::ceil(ft) - ft));
          if (edge * square < footprint) continue;  // too near a square's edge
          const float want = (int(fs) + int(ft)) % 2 == 0 ? 1.0f : 0.0f;
          ++nearPixels;
          nearError = std::fmax(nearError, std::fabs(got - want));
        } else if (footprint > period && std::fabs(p1.z) < 150 && std::fabs(p.z) < 150) {  // clear of the floor's end
          ++farPixels;
          farMean += got;
          farWorst = std::fmax(farWorst, std::fabs(got - 0.5));
        }
      }
    farMean /= std::max(1, farPixels);
    MESSAGE("near " << nearPixels << " px (worst " << nearError << "), far " << farPixels << " px (mean " << farMean
                    << ", worst " << farWorst << ")");
    CHECK(nearPixels > 200);
    CHECK(farPixels > 200);
    CHECK(nearError < 0.05);
    CHECK(farMean == doctest::Approx(0.5).epsilon(0.05));
    CHECK(farWorst < 0.1);  // point sampling would give 0 or 1 here
  }
}

TEST_SUITE("textures") {
  TEST_CASE("colour textures are decoded from sRGB; wrap modes repeat, clamp and mirror") {
    const test::ScratchDir dir;
    // Left half black, right half sRGB 128/255 grey.
    Image img;
    img.width = 64;
    img.height = 8;
    img.channelNames = {"R", "G", "B"};
    img.pixels.assign(size_t(img.width) * size_t(img.height) * 3, 0.0f);
    for (int y = 0; y < img.height; ++y)
      for (int x = img.width / 2; x < img.width; ++x)
        for (int c = 0; c < 3; ++c) img.pixels[(size_t(y) * size_t(img.width) + size_t(x)) * 3 + size_t(c)] = 128.0f / 255;
    const std::string path = dir.path("halves.png");
    writeDisplayImage(img, path);
    Scene scene;
    scene.textures = {{path, true, TextureWrap::Repeat}, {path, true, TextureWrap::Clamp}, {path, true, TextureWrap::Mirror}};
    const ImageTextures textures(scene.textures, dir.path("cache"));
    const double grey = std::pow((128.0 / 255 + 0.055) / 1.055, 2.4);  // the sRGB decoding, 0.2158
    auto at = [&](int texture, float s) { return textures.sample(texture, s, 0.5f, 0, 0, 0, 0).x; };
    CHECK(at(0, 0.75f) == doctest::Approx(grey).epsilon(0.01));
    CHECK(at(0, 0.25f) == doctest::Approx(0).epsilon(0.01));
    CHECK(at(0, 1.25f) == doctest::Approx(0).epsilon(0.01));     // repeat: as at 0.25
    CHECK(at(1, 1.25f) == doctest::Approx(grey).epsilon(0.01));  // clamp: the right edge
    CHECK(at(2, 1.25f) == doctest::Approx(grey).epsilon(0.01));  // mirror: as at 0.75
    CHECK(at(2, 1.75f) == doctest::Approx(0).epsilon(0.01));     // mirror: as at 0.25
    // A file that is no image is refused with its name.
    const std::string junk = dir.write("junk.png", "not a PNG");
    Scene bad;
    bad.textures = {{junk, true, TextureWrap::Repeat}};
    try {
      ImageTextures refused(bad.textures, dir.path("cache"));
      FAIL("expected an InputError");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find("junk.png") != std::string::npos);
    }
  }
}

TEST_SUITE("textures") {
  TEST_CASE("normal and bump maps tilt the shading normal as their closed forms predict") {
    // A 2×2 plane (|dp/du| = |dp/dv| = 2, tangent frame +x, +z, normal +y) under a directional light
    // straight down, kd = 1 and nothing else: the pixel at its centre reads N·L of the bent normal.
    const test::ScratchDir dir;
    auto floatTexture = [&](const std::string& name, auto value) {
      Image img;
      img.width = img.height = 256;
      img.channelNames = {"R", "G", "B"};
      img.pixels.resize(size_t(256) * 256 * 3);
      for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) {
          const Vec3f v = value((x + 0.5f) / 256);
          for (int c = 0; c < 3; ++c) img.pixels[(size_t(y) * 256 + size_t(x)) * 3 + size_t(c)] = v[c];
        }
      const std::string path = dir.path(name);
      writeExr(img, path, ExrPixelType::Float);
      return path;
    };
    auto centre = [&](const std::string& normalMap, const std::string& bumpMap, float bumpScale) {
      Scene s;
      s.render.width = s.render.height = 9;
      s.render.spp = 4;
      s.camera.position = {0, 3, 0};
      s.camera.lookAt = {0, 0, 0};
      s.camera.up = {0, 0, -1};
      s.camera.fovY = 20;
      Light sun;
      sun.type = LightType::Directional;
      sun.direction = {0, -1, 0};
      sun.intensity = Vec3f(1.0f);
      s.lights = {sun};
      Material m;
      m.kd = Vec3f(1.0f);
      m.ka = Vec3f(0.0f);
      if (!normalMap.empty()) {
        s.textures.push_back({normalMap, false, TextureWrap::Clamp});
        m.normalTexture = int(s.textures.size()) - 1;
      }
      if (!bumpMap.empty()) {
        s.textures.push_back({bumpMap, false, TextureWrap::Clamp});
        m.bumpTexture = int(s.textures.size()) - 1;
        m.bumpScale = bumpScale;
      }
      s.materials = {m};
      Object plane;
      plane.mesh = toTriangleMesh(makePlane(2));
      plane.mesh.triangleMaterials.assign(plane.mesh.triangleCount(), 0);
      plane.material = 0;
      s.objects.push_back(std::move(plane));
      const ImageTextures textures(s.textures, dir.path("cache"));
      RenderOptions options;
      options.textures = &textures;
      return render(s, options).at(4, 4, 0);
    };
    CHECK(centre("", "", 0) == doctest::Approx(1.0).epsilon(1e-4));
    // The flat normal map (0.5, 0.5, 1) changes nothing.
    CHECK(centre(floatTexture("flat.exr", [](float) { return Vec3f(0.5f, 0.5f, 1.0f); }), "", 0) ==
          doctest::Approx(1.0).epsilon(1e-3));
    // A map of n = (sin α, 0, cos α), α = 40°, in the frame (dp/du, dp/dv, n): N·L = cos α.
    const float alpha = 40 * float(M_PI) / 180;
    const std::string tilted = floatTexture("tilted.exr", [&](float) {
      return Vec3f(0.5f * (std::sin(alpha) + 1), 0.5f, 0.5f * (std::cos(alpha) + 1));
    });
    CHECK(centre(tilted, "", 0) == doctest::Approx(std::cos(alpha)).epsilon(2e-3));
    // Height h = s (texture across, = u): with scale k, dp'/du = (2, k, 0) and dp'/dv = (0, 0, 2),
    // so N·L = 2/√(k² + 4); k = 2 gives 1/√2.
    const std::string ramp = floatTexture("ramp.exr", [](float s) { return Vec3f(s, s, s); });
    CHECK(centre("", ramp, 2) == doctest::Approx(1 / std::sqrt(2.0)).epsilon(2e-3));
    CHECK(centre("", ramp, 0) == doctest::Approx(1.0).epsilon(1e-3));
  }
}
