#include "oiio_parts.h"
#include "write_atomically.h"

#include "geri/core/error.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <filesystem>
#include <memory>

namespace geri::oiio {

namespace {

std::string channelList(const OIIO::ImageSpec& spec) {
  std::string out;
  for (int c = 0; c < spec.nchannels; ++c)
    out += (c ? " " : "") + spec.channelnames[size_t(c)] + ":" + spec.channelformat(c).c_str();
  return out;
}

std::string windowOf(const OIIO::ImageSpec& spec) {
  return std::to_string(spec.width) + "x" + std::to_string(spec.height) + " at " + std::to_string(spec.x) + "," +
         std::to_string(spec.y);
}

}  // namespace

Image assembleExrCrops(const std::vector<std::string>& crops, const std::string& output) {
  if (crops.empty()) throw InputError({output, 0, 0, ""}, "no crops to assemble");
  OIIO::ImageSpec frame;
  Image whole;
  std::vector<int> owner;  // per pixel of the display window: the crop that covers it, or −1
  float renderSeconds = 0;
  bool timed = true;
  for (size_t i = 0; i < crops.size(); ++i) {
    const std::string& path = crops[i];
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError({path, 0, 0, ""}, "crop file does not exist");
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw InputError({path, 0, 0, ""}, "cannot read the crop: " + OIIO::geterror());
    const OIIO::ImageSpec spec = in->spec();
    if (in->format_name() != std::string("openexr"))
      throw InputError({path, 0, 0, ""}, std::string("is ") + in->format_name() + "; expected an OpenEXR crop");
    if (spec.depth != 1 || spec.full_depth != 1 || spec.full_width <= 0 || spec.full_height <= 0)
      throw InputError({path, 0, 0, ""}, "unsupported image layout; expected a 2-D scanline EXR");
    if (int64_t(spec.full_width) * spec.full_height * spec.nchannels > (int64_t(1) << 31))
      throw InputError({path, 0, 0, ""}, "display window too large to assemble");
    if (i == 0) {
      frame = spec;
      whole.width = spec.full_width;
      whole.height = spec.full_height;
      whole.channelNames = spec.channelnames;
      whole.pixels.assign(size_t(whole.width) * size_t(whole.height) * whole.channelCount(), 0.0f);
      owner.assign(size_t(whole.width) * size_t(whole.height), -1);
    } else {
      if (spec.full_x != frame.full_x || spec.full_y != frame.full_y || spec.full_width != frame.full_width ||
          spec.full_height != frame.full_height)
        throw InputError({path, 0, 0, ""}, "its display window (" + std::to_string(spec.full_width) + "x" +
                                               std::to_string(spec.full_height) + ") differs from that of " + crops[0] +
                                               " (" + std::to_string(frame.full_width) + "x" +
                                               std::to_string(frame.full_height) + "); expected crops of one frame");
      if (channelList(spec) != channelList(frame))
        throw InputError({path, 0, 0, ""}, "its channels (" + channelList(spec) + ") differ from those of " + crops[0] +
                                               " (" + channelList(frame) + "); expected crops of one render");
    }
    const int x0 = spec.x - spec.full_x, y0 = spec.y - spec.full_y;
    if (x0 < 0 || y0 < 0 || x0 + spec.width > whole.width || y0 + spec.height > whole.height)
      throw InputError({path, 0, 0, ""}, "its data window (" + windowOf(spec) + ") reaches outside the display window");
    std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()))
      throw InputError({path, 0, 0, ""}, "cannot read the crop's pixels: " + in->geterror());
    const size_t channels = whole.channelCount();
    for (int y = 0; y < spec.height; ++y)
      for (int x = 0; x < spec.width; ++x) {
        int& o = owner[size_t(y0 + y) * size_t(whole.width) + size_t(x0 + x)];
        if (o >= 0)
          throw InputError({path, 0, 0, ""}, "it overlaps " + crops[size_t(o)] + " (both hold pixel " +
                                                 std::to_string(x0 + x) + ", " + std::to_string(y0 + y) +
                                                 "); expected crops that share no pixel");
        o = int(i);
        std::copy_n(&pixels[(size_t(y) * size_t(spec.width) + size_t(x)) * channels], channels,
                    &whole.pixels[(size_t(y0 + y) * size_t(whole.width) + size_t(x0 + x)) * channels]);
      }
    const float seconds = spec.get_float_attribute("renderTimeSeconds", -1.0f);
    if (seconds < 0) timed = false;
    renderSeconds += seconds;
  }
  const auto gap = std::find(owner.begin(), owner.end(), -1);
  if (gap != owner.end()) {
    const size_t missing = size_t(std::count(owner.begin(), owner.end(), -1));
    const size_t at = size_t(gap - owner.begin());
    throw InputError({output, 0, 0, ""}, "the " + std::to_string(crops.size()) + " crops leave " +
                                             std::to_string(missing) + " pixels of the " + std::to_string(whole.width) +
                                             "x" + std::to_string(whole.height) + " frame uncovered (the first at " +
                                             std::to_string(at % size_t(whole.width)) + ", " +
                                             std::to_string(at / size_t(whole.width)) + "); expected crops covering it");
  }

  // The first crop's header and channel types over the display window.
  OIIO::ImageSpec spec = frame;
  spec.x = spec.full_x;
  spec.y = spec.full_y;
  spec.width = spec.full_width;
  spec.height = spec.full_height;
  spec.tile_width = spec.tile_height = spec.tile_depth = 0;
  if (timed) spec.attribute("renderTimeSeconds", renderSeconds);
  else spec.erase_attribute("renderTimeSeconds");
  writeAtomically(output, spec, [&](OIIO::ImageOutput& out) {
    return out.write_image(OIIO::TypeDesc::FLOAT, whole.pixels.data());
  });
  return whole;
}

}  // namespace geri::oiio
