// The comparison figures of `geri diff` that OpenImageIO computes (compare/src/compare.cpp).
#include "oiio_parts.h"

#include "geri/core/error.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <limits>

namespace geri::oiio {

detail::ImageComparison compareImages(const float* reference, const float* test, int width, int height,
                                      int channelCount, int c0, int c1, float warnThreshold) {
  const OIIO::ImageSpec spec(width, height, channelCount, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf a(spec, const_cast<float*>(reference));
  OIIO::ImageBuf b(spec, const_cast<float*>(test));
  const OIIO::ROI roi(0, width, 0, height, 0, 1, c0, c1);
  // The warning count is the pixels over the threshold; `error` also flags failures, so the
  // failure threshold is set out of reach and only a message from OpenImageIO means trouble.
  const OIIO::ImageBufAlgo::CompareResults r =
      OIIO::ImageBufAlgo::compare(a, b, std::numeric_limits<float>::max(), warnThreshold, roi);
  if (r.error) {
    const std::string why = OIIO::geterror();
    if (!why.empty()) throw RuntimeError("image comparison failed: " + why);
  }
  detail::ImageComparison c;
  c.meanError = r.meanerror;
  c.rmsError = r.rms_error;
  c.maxError = r.maxerror;
  c.maxX = r.maxx;
  c.maxY = r.maxy;
  c.overThreshold = size_t(r.nwarn);
  return c;
}

}  // namespace geri::oiio
