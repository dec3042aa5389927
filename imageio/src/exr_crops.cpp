#include "geri/imageio/exr_crops.h"

#include "oiio_module.h"

namespace geri {

// Read and written through OpenImageIO, which keeps every channel's stored type as it is.
Image assembleExrCrops(const std::vector<std::string>& crops, const std::string& output) {
  return detail::oiioModule().assembleExrCrops(crops, output);
}

}  // namespace geri
