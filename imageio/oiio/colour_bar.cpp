#include "oiio_parts.h"

#include "geri/core/colormap.h"
#include "geri/core/error.h"
#include "geri/core/srgb.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cstdio>

namespace geri::oiio {

Image colourBarImage(Colormap map, float low, float high, const std::string& title) {
  constexpr int kWidth = 180, kHeight = 400;
  constexpr int kBarLeft = 14, kBarRight = 46, kBarTop = 44, kBarBottom = kHeight - 20;
  OIIO::ImageBuf buf(OIIO::ImageSpec(kWidth, kHeight, 3, OIIO::TypeDesc::FLOAT));
  const float white[3] = {1, 1, 1}, black[3] = {0, 0, 0};
  OIIO::ImageBufAlgo::fill(buf, white);
  for (int y = kBarTop; y <= kBarBottom; ++y) {
    const float t = float(kBarBottom - y) / float(kBarBottom - kBarTop);
    const Vec3f c = colormapColour(map, t);
    const float encoded[3] = {srgbFromLinear(c.x), srgbFromLinear(c.y), srgbFromLinear(c.z)};
    for (int x = kBarLeft; x <= kBarRight; ++x) buf.setpixel(x, y, encoded);
  }
  auto text = [&](int x, int y, int size, const std::string& s) {
    if (!OIIO::ImageBufAlgo::render_text(buf, x, y, s, size, "DejaVuSans", black))
      throw RuntimeError("cannot draw a legend's labels (" + buf.geterror() +
                         "); install the DejaVu fonts (fonts-dejavu-core)");
  };
  text(kBarLeft, 26, 16, title);
  for (int i = 0; i <= 4; ++i) {
    const float t = float(i) / 4.0f;
    const int y = kBarBottom - int(std::lround(t * float(kBarBottom - kBarTop)));
    for (int x = kBarRight + 1; x <= kBarRight + 6; ++x) buf.setpixel(x, y, black);
    char label[32];
    std::snprintf(label, sizeof label, "%.3g", double(low + t * (high - low)));
    text(kBarRight + 10, y + 5, 14, label);
  }
  Image display;
  display.width = kWidth;
  display.height = kHeight;
  display.channelNames = {"R", "G", "B"};
  display.pixels.resize(size_t(kWidth) * kHeight * 3);
  if (!buf.get_pixels(OIIO::ROI(0, kWidth, 0, kHeight, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, display.pixels.data()))
    throw RuntimeError("cannot draw a legend: " + buf.geterror());
  return display;
}

}  // namespace geri::oiio
