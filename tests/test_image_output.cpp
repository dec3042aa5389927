#include "geri/imageio/image_io.h"
#include "geri/core/colormap.h"
#include "geri/core/srgb.h"

#include <OpenImageIO/imageio.h>
#include <doctest/doctest.h>

#include <filesystem>
#include <unistd.h>

using namespace geri;
namespace fs = std::filesystem;

namespace {
fs::path scratchDir(const char* name) {
  const fs::path dir = fs::temp_directory_path() / ("geri-test-" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Image smallImage() {
  Image im;
  im.width = 3;
  im.height = 2;
  im.channelNames = {"R", "G", "B", "A", "Z", "objectId"};
  for (int i = 0; i < 6; ++i) {
    const float v = float(i) * 0.25f;
    im.pixels.insert(im.pixels.end(), {v, 2 * v, 0.125f, 1.0f, 1000.0f + float(i) * 0.001f, float(2049 + i)});
  }
  return im;
}
}  // namespace

TEST_SUITE("image_output") {
  TEST_CASE("EXR round trip: channel names, half colour, float depth and ids, no temporary left") {
    const fs::path dir = scratchDir("exr");
    const Image im = smallImage();
    const std::string path = (dir / "sub" / "out.exr").string();  // missing folder is created
    writeExr(im, path, ExrPixelType::Half);
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    const OIIO::ImageSpec& spec = in->spec();
    CHECK(spec.width == 3);
    CHECK(spec.height == 2);
    std::vector<float> back(size_t(spec.width * spec.height * spec.nchannels));
    REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, back.data()));
    for (size_t c = 0; c < im.channelCount(); ++c) {
      const int k = spec.channelindex(im.channelNames[c]);
      REQUIRE(k >= 0);
      CHECK(spec.channelformat(k) ==
            ((im.channelNames[c] == "Z" || im.channelNames[c] == "objectId") ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF));
      for (int p = 0; p < 6; ++p) CHECK(back[size_t(p * spec.nchannels + k)] == im.pixels[size_t(p) * 6 + c]);
    }
    in->close();
    size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir / "sub")) files += e.is_regular_file();
    CHECK(files == 1);
  }

  TEST_CASE("a failed write leaves nothing behind") {
    const fs::path dir = scratchDir("fail");
    const fs::path blocker = dir / "file";
    { std::FILE* f = std::fopen(blocker.c_str(), "w"); std::fclose(f); }
    CHECK_THROWS(writeExr(smallImage(), (blocker / "out.exr").string(), ExrPixelType::Float));
    CHECK_THROWS(writePreview(smallImage(), (dir / "out.unknownformat").string()));
    size_t entries = 0;
    for (const auto& e : fs::directory_iterator(dir)) entries += 1 + 0 * e.is_regular_file();
    CHECK(entries == 1);
  }

  TEST_CASE("a colour-bar legend shows the map bottom to top, with dark labels on white") {
    const Image bar = colourBarImage(Colormap::Diverging, -2.0f, 2.0f, "mean_curvature");
    REQUIRE(bar.channelNames == std::vector<std::string>{"R", "G", "B"});
    auto pixel = [&](int x, int y) {
      const float* p = &bar.pixels[(size_t(y) * size_t(bar.width) + size_t(x)) * 3];
      return Vec3f(p[0], p[1], p[2]);
    };
    // The bar's column: its top is the map's end (red), its bottom the start (blue), both as sRGB.
    const Vec3f top = pixel(30, 44), bottom = pixel(30, bar.height - 20);
    const Vec3f red = colormapColour(Colormap::Diverging, 1), blue = colormapColour(Colormap::Diverging, 0);
    CHECK(top.x == doctest::Approx(srgbFromLinear(red.x)).epsilon(0.01));
    CHECK(bottom.z == doctest::Approx(srgbFromLinear(blue.z)).epsilon(0.01));
    CHECK(pixel(bar.width - 1, bar.height - 1).x == 1.0f);  // white margin
    // The labels are drawn: somewhere right of the bar is dark.
    float darkest = 1;
    for (int y = 0; y < bar.height; ++y)
      for (int x = 60; x < bar.width; ++x) darkest = std::min(darkest, pixel(x, y).x);
    CHECK(darkest < 0.3f);
  }

  TEST_CASE("preview tone curve: identity below the shoulder, monotone, bounded") {
    CHECK(displayFromLinear(0) == 0);
    CHECK(displayFromLinear(0.5f) == doctest::Approx(1.055 * std::pow(0.5, 1 / 2.4) - 0.055));
    float previous = 0;
    for (float x = 0.01f; x < 100; x *= 1.1f) {
      const float y = displayFromLinear(x);
      CHECK(y >= previous);
      CHECK(y <= 1.0f);
      previous = y;
    }
    CHECK(displayFromLinear(NAN) == 0);
  }
}
