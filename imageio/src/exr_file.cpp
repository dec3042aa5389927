// Rendered frames' EXR files through OpenEXR itself: every render writes one, so this path must
// not need the OpenImageIO module (oiio_module.h). The files are those OpenImageIO wrote for
// geri before: the same channels, types, windows, compression and attribute names and types.
#include "geri/imageio/image_io.h"

#include "atomic_file.h"
#include "geri/core/builtin_aovs.h"
#include "geri/core/error.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

namespace geri {

namespace {

// OpenEXR compresses blocks of scanlines on its own thread pool, made once.
void useAllCoresForCompression() {
  static std::once_flag once;
  std::call_once(once, [] { Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency()))); });
}

// Our matrices act on column vectors (p′ = M·p), Imath's on row vectors (p′ = p·M): transposed.
Imath::M44f imathMatrix(const std::array<double, 16>& m) {
  Imath::M44f t;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) t[j][i] = float(m[size_t(4 * i + j)]);
  return t;
}

std::array<double, 16> ourMatrix(const Imath::M44f& t) {
  std::array<double, 16> m{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m[size_t(4 * i + j)] = t[j][i];
  return m;
}

template <class Attribute>
const Attribute* attribute(const Imf::Header& header, const char* name) {
  return header.findTypedAttribute<Attribute>(name);
}

}  // namespace

void writeExr(const Image& image, const std::string& path, ExrPixelType pixelType, const ExrFrameHeader& header,
              const std::string& software) {
  if (image.width <= 0 || image.height <= 0 || image.channelCount() == 0)
    throw RuntimeError(path + ": cannot write an empty image");
  // A crop's pixels are its data window; the display window is the whole frame's.
  const Imath::Box2i display({0, 0}, {image.fullWidth() - 1, image.fullHeight() - 1});
  const Imath::Box2i data({image.originX, image.originY},
                          {image.originX + image.width - 1, image.originY + image.height - 1});
  Imf::Header h(display, data, 1.0f, Imath::V2f(0, 0), 1.0f, Imf::INCREASING_Y, Imf::ZIP_COMPRESSION);
  const size_t channels = image.channelCount();
  std::vector<Imf::PixelType> types(channels, Imf::FLOAT);
  for (size_t c = 0; c < channels; ++c)
    if (pixelType == ExrPixelType::Half && !alwaysFloatChannel(image.channelNames[c])) types[c] = Imf::HALF;
  for (size_t c = 0; c < channels; ++c) h.channels().insert(image.channelNames[c], Imf::Channel(types[c]));
  h.insert("Software", Imf::StringAttribute(software));
  if (header.hasCamera) {
    h.insert("worldToCamera", Imf::M44fAttribute(imathMatrix(header.worldToCamera)));
    h.insert("worldToNDC", Imf::M44fAttribute(imathMatrix(header.worldToNdc)));
  }
  if (header.renderSeconds >= 0) h.insert("renderTimeSeconds", Imf::FloatAttribute(float(header.renderSeconds)));
  if (header.samplesPerPixel > 0) {
    h.insert("geri:samplesPerPixel", Imf::IntAttribute(header.samplesPerPixel));
    h.insert("geri:seed", Imf::StringAttribute(std::to_string(header.seed)));  // 64 bits: no EXR integer holds it
    h.insert("geri:frame", Imf::IntAttribute(header.frame));
    h.insert("geri:frameTime", Imf::FloatAttribute(float(header.frameSeconds)));
    if (!header.sceneHash.empty()) h.insert("geri:sceneHash", Imf::StringAttribute(header.sceneHash));
  }
  for (const auto& [name, value] : header.stringAttributes) h.insert(name, Imf::StringAttribute(value));

  // A band of rows at a time is converted into the file's own layout — half channels as half
  // (Imath's rounding, to nearest even), the others float — so a large image is never copied
  // whole. Half's largest finite value is 65504: brighter values are held there rather than
  // written as infinity (a firefly, not a hole in every later operation on the image).
  constexpr float kHalfMax = 65504.0f;
  constexpr int kBand = 64;
  std::vector<size_t> offset(channels);
  size_t pixelBytes = 0;
  for (size_t c = 0; c < channels; ++c) {
    offset[c] = pixelBytes;
    pixelBytes += types[c] == Imf::HALF ? 2 : 4;
  }
  const size_t rowBytes = size_t(image.width) * pixelBytes;
  useAllCoresForCompression();
  detail::writeAtomically(path, [&](const std::string& temporary) -> std::string {
    try {
      Imf::OutputFile out(temporary.c_str(), h);
      std::vector<char> band(rowBytes * size_t(std::min(kBand, image.height)));
      for (int y0 = 0; y0 < image.height; y0 += kBand) {
        const int y1 = std::min(image.height, y0 + kBand);
        const float* from = image.pixels.data() + size_t(y0) * size_t(image.width) * channels;
        char* to = band.data();
        for (size_t p = 0, pixels = size_t(y1 - y0) * size_t(image.width); p < pixels; ++p)
          for (size_t c = 0; c < channels; ++c, ++from) {
            if (types[c] == Imf::HALF) {
              const uint16_t bits = Imath::half(std::clamp(*from, -kHalfMax, kHalfMax)).bits();
              std::memcpy(to, &bits, 2);
              to += 2;
            } else {
              std::memcpy(to, from, 4);
              to += 4;
            }
          }
        Imf::FrameBuffer buffer;
        for (size_t c = 0; c < channels; ++c)
          buffer.insert(image.channelNames[c],
                        Imf::Slice::Make(types[c], band.data() + offset[c], Imath::V2i(image.originX, image.originY + y0),
                                         image.width, y1 - y0, pixelBytes, rowBytes));
        out.setFrameBuffer(buffer);
        out.writePixels(y1 - y0);
      }
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  });
}

ExrFrameHeader readExrFrameHeader(const std::string& path, std::string* software) {
  ExrFrameHeader h;
  try {
    const Imf::InputFile in(path.c_str());
    const Imf::Header& header = in.header();
    const auto* toCamera = attribute<Imf::M44fAttribute>(header, "worldToCamera");
    const auto* toNdc = attribute<Imf::M44fAttribute>(header, "worldToNDC");
    if (toCamera && toNdc) {
      h.hasCamera = true;
      h.worldToCamera = ourMatrix(toCamera->value());
      h.worldToNdc = ourMatrix(toNdc->value());
    }
    if (const auto* a = attribute<Imf::FloatAttribute>(header, "renderTimeSeconds")) h.renderSeconds = a->value();
    if (const auto* a = attribute<Imf::IntAttribute>(header, "geri:samplesPerPixel")) h.samplesPerPixel = a->value();
    if (const auto* a = attribute<Imf::StringAttribute>(header, "geri:seed"))
      h.seed = std::strtoull(a->value().c_str(), nullptr, 10);
    if (const auto* a = attribute<Imf::IntAttribute>(header, "geri:frame")) h.frame = a->value();
    if (const auto* a = attribute<Imf::FloatAttribute>(header, "geri:frameTime")) h.frameSeconds = a->value();
    if (const auto* a = attribute<Imf::StringAttribute>(header, "geri:sceneHash")) h.sceneHash = a->value();
    for (auto it = header.begin(); it != header.end(); ++it) {
      const std::string name = it.name();
      const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute());
      if (!s || name.find(':') != std::string::npos || name == "Software" || name == "capDate") continue;
      h.stringAttributes.emplace_back(name, s->value());
    }
    if (software) {
      const auto* a = attribute<Imf::StringAttribute>(header, "Software");
      *software = a ? a->value() : "";
    }
  } catch (const std::exception& e) {
    throw InputError({path, 0, 0, ""}, std::string("cannot read the image: ") + e.what());
  }
  return h;
}

std::string exrSceneHash(const std::string& path) {
  try {
    const Imf::InputFile in(path.c_str());
    const auto* a = attribute<Imf::StringAttribute>(in.header(), "geri:sceneHash");
    return a ? a->value() : "";
  } catch (const std::exception&) {
    return "";  // a missing or foreign file simply has no hash
  }
}

}  // namespace geri
