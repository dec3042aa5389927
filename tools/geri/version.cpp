#include "version.h"

// Version headers only: none of these loads or starts its library.
#include <OpenEXR/OpenEXRConfig.h>
#include <OpenImageIO/oiioversion.h>
#include <embree3/rtcore_config.h>
#include <opensubdiv/version.h>
#include <tbb/version.h>

#include <string>

namespace geri::cli {

std::string versionText() {
  const std::string openSubdiv = std::to_string(OPENSUBDIV_VERSION_MAJOR) + "." +
                                 std::to_string(OPENSUBDIV_VERSION_MINOR) + "." +
                                 std::to_string(OPENSUBDIV_VERSION_PATCH);
  // TBB says which library the process loaded; the others are the headers geri was built with,
  // which Debian's library packages keep to their soname.
  return std::string("geri ") + GERI_VERSION + "\nbuilt with Embree " + RTC_VERSION_STRING + ", OpenImageIO " +
         OIIO_VERSION_STRING + ", OpenEXR " + OPENEXR_VERSION_STRING + ", OpenSubdiv " + openSubdiv + ", TBB " +
         TBB_VERSION_STRING + " (running with TBB " + TBB_runtime_version() + ")";
}

}  // namespace geri::cli
