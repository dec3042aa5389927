// Image files read as data (ImageFileReader, readImage) and 8-bit display images written.
#include "oiio_parts.h"
#include "write_atomically.h"

#include <OpenImageIO/imageio.h>

namespace geri::oiio {

namespace {

class OiioImageFile final : public detail::OpenedImageFile {
 public:
  explicit OiioImageFile(std::unique_ptr<OIIO::ImageInput> input) : input_(std::move(input)) {
    const OIIO::ImageSpec& spec = input_->spec();
    width = spec.width;
    height = spec.height;
    depth = spec.depth;
    channelCount = spec.nchannels;
    channelNames = spec.channelnames;
    // Relative to the display window's own origin, which OpenEXR allows to be anywhere.
    originX = spec.x - spec.full_x;
    originY = spec.y - spec.full_y;
    displayWidth = spec.full_width;
    displayHeight = spec.full_height;
    const OIIO::TypeDesc format = spec.channelformats.empty() ? spec.format : spec.channelformats[0];
    storesFloat = format.is_floating_point();
  }

  bool readPixels(std::vector<float>& pixels, std::string& error) override {
    pixels.resize(size_t(width) * size_t(height) * size_t(channelCount));
    if (input_->read_image(0, 0, 0, channelCount, OIIO::TypeDesc::FLOAT, pixels.data())) return true;
    error = input_->geterror();
    return false;
  }

 private:
  std::unique_ptr<OIIO::ImageInput> input_;
};

}  // namespace

std::unique_ptr<detail::OpenedImageFile> openImageFile(const std::string& path, std::string& error) {
  auto input = OIIO::ImageInput::open(path);
  if (!input) {
    error = OIIO::geterror();
    return nullptr;
  }
  return std::make_unique<OiioImageFile>(std::move(input));
}

void writeRgb8(const std::string& path, int width, int height, const unsigned char* pixels) {
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  writeAtomically(path, spec, [&](OIIO::ImageOutput& out) { return out.write_image(OIIO::TypeDesc::UINT8, pixels); });
}

}  // namespace geri::oiio
