// Private to the OpenImageIO module: its parts, one source each, gathered by module.cpp into the
// OiioModule the programs load (imageio/src/oiio_module.h describes each operation).
#pragma once

#include "oiio_module.h"

namespace geri::oiio {

std::unique_ptr<detail::OpenedImageFile> openImageFile(const std::string& path, std::string& error);  // image_file.cpp
void writeRgb8(const std::string& path, int width, int height, const unsigned char* pixels);        // image_file.cpp
Image colourBarImage(Colormap map, float low, float high, const std::string& title);               // colour_bar.cpp
std::unique_ptr<TextureSampler> imageTextures(const std::vector<Texture>& textures,
                                              const std::string& cacheFolder);                    // texture_system.cpp
std::vector<std::string> warpFilterNames();                                                         // resample.cpp
Image warpByMatrix(const Image& source, const WarpMatrix& outputFromInput, const std::string& filter);
Image stWarp(const Image& source, const std::vector<float>& st, const Image& like, const std::string& filter);
WarpImageFile readWarpImage(const std::string& path);
void writeWarpImage(const Image& image, const WarpImageFile& like, const std::string& path);
Image assembleExrCrops(const std::vector<std::string>& crops, const std::string& output);            // exr_crops.cpp
detail::ImageComparison compareImages(const float* reference, const float* test, int width, int height,
                                      int channelCount, int c0, int c1, float warnThreshold);      // compare.cpp

}  // namespace geri::oiio
