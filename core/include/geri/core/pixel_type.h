// The pixel type of written EXR colour channels: chosen by the scene (render.pixel_type), used
// by the image writer.
#pragma once

namespace geri {

enum class ExrPixelType { Half, Float };

}  // namespace geri
