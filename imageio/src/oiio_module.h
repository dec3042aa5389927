// Private to imageio (and compare, which shares its module): everything geri does through
// OpenImageIO, built as a module of its own (imageio/oiio/, libgeri-oiio.so) that is loaded on
// first need. OpenImageIO brings about 260 shared libraries with it; loading them took 0.3–0.6 s
// and ~115 MB per process here, which a render that reads no texture and writes no PNG (its EXR
// is written through OpenEXR, exr_file.cpp) never pays now.
//
// The module and the programs are built together from one tree, so the interface is plain C++
// (one compiler, one standard library): the module's exceptions are geri's own and reach the
// caller as they would from a linked library.
#pragma once

#include "geri/core/colormap.h"
#include "geri/core/image.h"
#include "geri/core/texture.h"
#include "geri/core/texture_sampler.h"
#include "geri/imageio/warp.h"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace geri::detail {

// An image file opened for reading (ImageFileReader's state): its first subimage's layout.
class OpenedImageFile {
 public:
  virtual ~OpenedImageFile() = default;
  int width = 0, height = 0, depth = 0, channelCount = 0;
  std::vector<std::string> channelNames;
  int originX = 0, originY = 0, displayWidth = 0, displayHeight = 0;
  bool storesFloat = false;
  // Every channel as float, interleaved; false with `error` set on failure.
  virtual bool readPixels(std::vector<float>& pixels, std::string& error) = 0;
};

// OpenImageIO's comparison figures over one region of two images (ImageBufAlgo::compare).
struct ImageComparison {
  double meanError = 0, rmsError = 0, maxError = 0;
  int maxX = 0, maxY = 0;
  size_t overThreshold = 0;  // pixels with a value over the warning threshold
};

class OiioModule {
 public:
  virtual ~OiioModule() = default;
  // The image at `path`, or nullptr with `error` set (OpenImageIO's message) when it cannot be opened.
  virtual std::unique_ptr<OpenedImageFile> openImageFile(const std::string& path, std::string& error) const = 0;
  // Writes width × height RGB 8-bit sRGB pixels in the format the extension names, whole or not at all.
  virtual void writeRgb8(const std::string& path, int width, int height, const unsigned char* pixels) const = 0;
  virtual Image colourBarImage(Colormap map, float low, float high, const std::string& title) const = 0;
  // ImageTextures' sampler (imageio/textures.h).
  virtual std::unique_ptr<TextureSampler> imageTextures(const std::vector<Texture>& textures,
                                                        const std::string& cacheFolder) const = 0;
  // The warps' resampling by OpenImageIO's filters (warp.cpp checks the arguments first).
  virtual std::vector<std::string> warpFilterNames() const = 0;
  virtual Image warpByMatrix(const Image& source, const WarpMatrix& outputFromInput, const std::string& filter) const = 0;
  // `source` sampled at `st` (per output pixel of a width × height image, two fractions of the
  // source's size) with `filter`; the output takes `like`'s size and channels.
  virtual Image stWarp(const Image& source, const std::vector<float>& st, const Image& like,
                       const std::string& filter) const = 0;
  virtual WarpImageFile readWarpImage(const std::string& path) const = 0;
  virtual void writeWarpImage(const Image& image, const WarpImageFile& like, const std::string& path) const = 0;
  virtual Image assembleExrCrops(const std::vector<std::string>& crops, const std::string& output) const = 0;
  // Channels [c0, c1) of two interleaved float images of one size.
  virtual ImageComparison compareImages(const float* reference, const float* test, int width, int height,
                                        int channelCount, int c0, int c1, float warnThreshold) const = 0;
};

// The module, loaded on the first call (from $GERI_OIIO_MODULE when set, else beside the
// program as installed, else in the build tree). Throws RuntimeError naming where it looked and
// why it failed when it cannot be loaded.
const OiioModule& oiioModule();

}  // namespace geri::detail

// The module's one exported symbol: its implementation of OiioModule (built with the same tree;
// kOiioModuleInterface guards against a stale module from another build being picked up).
inline constexpr int kOiioModuleInterface = 1;
extern "C" const geri::detail::OiioModule* geri_oiio_module(int interfaceVersion);
