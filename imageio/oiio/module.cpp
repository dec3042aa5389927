// The OpenImageIO module's entry: its parts as the OiioModule the programs load
// (imageio/src/oiio_module.h).
#include "oiio_parts.h"

namespace geri::oiio {

namespace {

class Module final : public detail::OiioModule {
 public:
  std::unique_ptr<detail::OpenedImageFile> openImageFile(const std::string& path, std::string& error) const override {
    return oiio::openImageFile(path, error);
  }
  void writeRgb8(const std::string& path, int width, int height, const unsigned char* pixels) const override {
    oiio::writeRgb8(path, width, height, pixels);
  }
  Image colourBarImage(Colormap map, float low, float high, const std::string& title) const override {
    return oiio::colourBarImage(map, low, high, title);
  }
  std::unique_ptr<TextureSampler> imageTextures(const std::vector<Texture>& textures,
                                                const std::string& cacheFolder) const override {
    return oiio::imageTextures(textures, cacheFolder);
  }
  std::vector<std::string> warpFilterNames() const override { return oiio::warpFilterNames(); }
  Image warpByMatrix(const Image& source, const WarpMatrix& m, const std::string& filter) const override {
    return oiio::warpByMatrix(source, m, filter);
  }
  Image stWarp(const Image& source, const std::vector<float>& st, const Image& like,
               const std::string& filter) const override {
    return oiio::stWarp(source, st, like, filter);
  }
  WarpImageFile readWarpImage(const std::string& path) const override { return oiio::readWarpImage(path); }
  void writeWarpImage(const Image& image, const WarpImageFile& like, const std::string& path) const override {
    oiio::writeWarpImage(image, like, path);
  }
  Image assembleExrCrops(const std::vector<std::string>& crops, const std::string& output) const override {
    return oiio::assembleExrCrops(crops, output);
  }
  detail::ImageComparison compareImages(const float* reference, const float* test, int width, int height,
                                        int channelCount, int c0, int c1, float warnThreshold) const override {
    return oiio::compareImages(reference, test, width, height, channelCount, c0, c1, warnThreshold);
  }
};

}  // namespace

}  // namespace geri::oiio

extern "C" __attribute__((visibility("default"))) const geri::detail::OiioModule* geri_oiio_module(int interfaceVersion) {
  if (interfaceVersion != kOiioModuleInterface) return nullptr;
  static const geri::oiio::Module module;
  return &module;
}
