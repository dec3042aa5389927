// Private to the OpenImageIO module: its files written whole or not at all (atomic_file.h).
#pragma once

#include <OpenImageIO/imageio.h>

#include <functional>
#include <string>

namespace geri::oiio {

// Writes the image through `writePixels` (given the open output) to a temporary beside `path`
// and renames it into place. Creates missing parent folders; throws RuntimeError on failure.
void writeAtomically(const std::string& path, const OIIO::ImageSpec& spec,
                     const std::function<bool(OIIO::ImageOutput&)>& writePixels);

}  // namespace geri::oiio
