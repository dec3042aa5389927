// The warps' resampling by OpenImageIO's filters and their image files (imageio/src/warp.cpp
// checks the arguments and computes the maps).
#include "oiio_parts.h"
#include "write_atomically.h"

#include "geri/core/error.h"

#include <OpenImageIO/Imath.h>
#include <OpenImageIO/filter.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <filesystem>

namespace geri {

struct WarpImageHeader {
  OIIO::ImageSpec spec;
};

namespace oiio {

namespace {

OIIO::ImageBuf imageBufOf(const Image& image) {
  OIIO::ImageSpec spec(image.width, image.height, int(image.channelCount()), OIIO::TypeDesc::FLOAT);
  spec.channelnames = image.channelNames;
  OIIO::ImageBuf buf(spec);
  buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, image.pixels.data());
  return buf;
}

Image imageOf(const OIIO::ImageBuf& buf, const Image& like) {
  Image out;
  out.width = like.width;
  out.height = like.height;
  out.channelNames = like.channelNames;
  out.pixels.assign(size_t(out.width) * size_t(out.height) * out.channelCount(), 0.0f);
  if (!buf.get_pixels(OIIO::ROI(0, out.width, 0, out.height, 0, 1, 0, int(out.channelCount())),
                      OIIO::TypeDesc::FLOAT, out.pixels.data()))
    throw RuntimeError("warp: cannot read the resampled pixels: " + buf.geterror());
  return out;
}

}  // namespace

std::vector<std::string> warpFilterNames() {
  std::vector<std::string> names;
  for (int i = 0; i < OIIO::Filter2D::num_filters(); ++i) {
    OIIO::FilterDesc d;
    OIIO::Filter2D::get_filterdesc(i, &d);
    names.emplace_back(d.name);
  }
  return names;
}

Image warpByMatrix(const Image& source, const WarpMatrix& m, const std::string& filter) {
  // Imath's matrices act on row vectors (p′ = p·M): ours transposed.
  Imath::M33f rowVectorMatrix;
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 3; ++column) rowVectorMatrix[row][column] = float(m[size_t(column * 3 + row)]);
  const OIIO::ImageBuf src = imageBufOf(source);
  OIIO::ImageBuf dst;
  // dst takes src's window (recompute_roi false); what maps from outside the source is black.
  if (!OIIO::ImageBufAlgo::warp(dst, src, rowVectorMatrix, filter, 0.0f, false, OIIO::ImageBuf::WrapBlack))
    throw RuntimeError("warp: " + dst.geterror());
  return imageOf(dst, source);
}

Image stWarp(const Image& source, const std::vector<float>& stPixels, const Image& like, const std::string& filter) {
  OIIO::ImageBuf st(OIIO::ImageSpec(like.width, like.height, 2, OIIO::TypeDesc::FLOAT));
  st.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, stPixels.data());
  const OIIO::ImageBuf src = imageBufOf(source);
  OIIO::ImageBuf dst;
  if (!OIIO::ImageBufAlgo::st_warp(dst, src, st, filter)) throw RuntimeError("warp: " + dst.geterror());
  return imageOf(dst, like);
}

WarpImageFile readWarpImage(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError({path, 0, 0, ""}, "image file does not exist");
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError({path, 0, 0, ""}, "cannot read the image: " + OIIO::geterror());
  const OIIO::ImageSpec spec = in->spec();
  if (spec.depth != 1 || spec.full_depth != 1 || spec.full_width <= 0 || spec.full_height <= 0)
    throw InputError({path, 0, 0, ""}, "unsupported image layout; expected a 2-D image");
  if (int64_t(spec.full_width) * spec.full_height * spec.nchannels > (int64_t(1) << 31) ||
      int64_t(spec.width) * spec.height * spec.nchannels > (int64_t(1) << 31))
    throw InputError({path, 0, 0, ""}, "image too large to warp");
  std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()))
    throw InputError({path, 0, 0, ""}, "cannot read the image's pixels: " + in->geterror());
  WarpImageFile file;
  Image& image = file.image;
  image.width = spec.full_width;
  image.height = spec.full_height;
  image.channelNames = spec.channelnames;
  const size_t channels = size_t(spec.nchannels);
  image.pixels.assign(size_t(image.width) * size_t(image.height) * channels, 0.0f);
  // The data window's pixels in display coordinates; any outside the display window are dropped.
  for (int y = 0; y < spec.height; ++y) {
    const int dy = spec.y - spec.full_y + y;
    if (dy < 0 || dy >= image.height) continue;
    for (int x = 0; x < spec.width; ++x) {
      const int dx = spec.x - spec.full_x + x;
      if (dx < 0 || dx >= image.width) continue;
      std::copy_n(&pixels[(size_t(y) * size_t(spec.width) + size_t(x)) * channels], channels,
                  &image.pixels[(size_t(dy) * size_t(image.width) + size_t(dx)) * channels]);
    }
  }
  auto header = std::make_shared<WarpImageHeader>();
  header->spec = spec;
  file.header = header;
  return file;
}

void writeWarpImage(const Image& image, const WarpImageFile& like, const std::string& path) {
  OIIO::ImageSpec spec = like.header ? like.header->spec : OIIO::ImageSpec(image.width, image.height,
                                                                            int(image.channelCount()), OIIO::TypeDesc::FLOAT);
  if (spec.nchannels != int(image.channelCount()))
    throw RuntimeError("warp: " + path + ": the image has " + std::to_string(image.channelCount()) +
                       " channels, its header " + std::to_string(spec.nchannels));
  spec.channelnames = image.channelNames;
  // The whole display window is written: the data window becomes it.
  spec.x = spec.full_x;
  spec.y = spec.full_y;
  spec.width = spec.full_width = image.width;
  spec.height = spec.full_height = image.height;
  spec.tile_width = spec.tile_height = spec.tile_depth = 0;
  spec.erase_attribute("worldToNDC");
  spec.erase_attribute("geri:sceneHash");
  writeAtomically(path, spec, [&](OIIO::ImageOutput& out) {
    return out.write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
  });
}

}  // namespace oiio
}  // namespace geri
