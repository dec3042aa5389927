#include "write_atomically.h"

#include "atomic_file.h"
#include "geri/core/error.h"

namespace geri::oiio {

void writeAtomically(const std::string& path, const OIIO::ImageSpec& spec,
                     const std::function<bool(OIIO::ImageOutput&)>& writePixels) {
  detail::writeAtomically(path, [&](const std::string& temporary) -> std::string {
    auto out = OIIO::ImageOutput::create(temporary);
    if (!out) throw RuntimeError(path + ": no image writer for this file type (" + OIIO::geterror() + ")");
    if (out->open(temporary, spec) && writePixels(*out) && out->close()) return "";
    const std::string why = out->geterror();
    return why.empty() ? "unknown error" : why;
  });
}

}  // namespace geri::oiio
