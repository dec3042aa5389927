#include "geri/imageio/image_io.h"

#include "atomic_file.h"
#include "geri/core/error.h"
#include "geri/core/srgb.h"
#include "geri/imageio/image_reader.h"
#include "oiio_module.h"

#include <algorithm>
#include <cmath>
#include <vector>
#include <filesystem>
#include <functional>
#include <memory>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <signal.h>
#include <unistd.h>

namespace geri {

namespace fs = std::filesystem;

std::vector<ImageTemporary> imageTemporaries(const std::string& path) {
  const fs::path target(path);
  // The names temporaryBeside() gives: ".<stem>.tmp<pid>@<host><ext>", or ".<stem>.tmp<pid><ext>".
  const std::string prefix = "." + target.stem().string() + ".tmp", extension = target.extension().string();
  std::vector<ImageTemporary> found;
  std::error_code ec;
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + extension.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - extension.size(), extension.size(), extension) != 0)
      continue;
    const std::string writer = name.substr(prefix.size(), name.size() - prefix.size() - extension.size());
    const size_t at = writer.find('@');
    const std::string pid = writer.substr(0, at);
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9) continue;
    const std::string host = at == std::string::npos ? "" : writer.substr(at + 1);
    if (at != std::string::npos && (host.empty() || host.find_first_of("@/.") != std::string::npos)) continue;
    found.push_back({it->path().string(), std::stol(pid), host});
  }
  std::sort(found.begin(), found.end(), [](const ImageTemporary& a, const ImageTemporary& b) { return a.path < b.path; });
  return found;
}

void removeStaleTemporaries(const std::string& path) {
  const std::string here = detail::shortHostName();
  for (const ImageTemporary& t : imageTemporaries(path)) {
    if (!t.host.empty() && t.host != here) continue;  // another machine's process: not ours to judge
    if (::kill(pid_t(t.pid), 0) == 0 || errno != ESRCH) continue;  // still running, or not ours to judge
    std::error_code ec;
    fs::remove(t.path, ec);
  }
}

float displayFromLinear(float linear) {
  constexpr float kShoulder = 0.8f;
  float x = std::isfinite(linear) ? std::max(linear, 0.0f) : (linear > 0 ? 1.0f : 0.0f);
  if (x > kShoulder) x = kShoulder + (1.0f - kShoulder) * (1.0f - std::exp(-(x - kShoulder) / (1.0f - kShoulder)));
  return srgbFromLinear(x);
}

Image readImage(const std::string& path, PixelEncoding* encoding) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError({path, 0, 0, ""}, "file does not exist");
  if (fs::is_directory(path, ec)) throw InputError({path, 0, 0, ""}, "is a directory; expected an image file");
  ImageFileReader in(path);
  if (!in.opened()) {
    std::string why = in.error();
    if (why.empty()) why = "not an image format OpenImageIO reads";
    throw InputError({path, 0, 0, ""}, "cannot read image: " + why);
  }
  if (in.width() <= 0 || in.height() <= 0 || in.channelCount() <= 0 || in.depth() != 1)
    throw InputError({path, 0, 0, ""}, "unsupported image layout (" + std::to_string(in.width()) + "x" +
                                           std::to_string(in.height()) + ", " + std::to_string(in.channelCount()) +
                                           " channels, depth " + std::to_string(in.depth()) + ")");
  if (int64_t(in.width()) * in.height() * in.channelCount() > (int64_t(1) << 31))
    throw InputError({path, 0, 0, ""}, "image too large to compare");
  Image image;
  image.width = in.width();
  image.height = in.height();
  image.channelNames = in.channelNames();
  image.originX = in.originX();
  image.originY = in.originY();
  if (image.cropped() || in.displayWidth() != image.width || in.displayHeight() != image.height) {
    image.displayWidth = in.displayWidth();
    image.displayHeight = in.displayHeight();
  }
  if (!in.readPixels(image.pixels)) throw InputError({path, 0, 0, ""}, "cannot read pixels: " + in.error());
  if (encoding) *encoding = in.storesFloat() ? PixelEncoding::Linear : PixelEncoding::SRGB;
  return image;
}

namespace {

// R, G, B of `image` as 8-bit values, each through `encode` (which maps to [0, 1]).
template <class Encode>
void writeRgb8(const Image& image, const std::string& path, Encode encode) {
  const int r = image.channelIndex("R"), g = image.channelIndex("G"), b = image.channelIndex("B");
  if (r < 0 || g < 0 || b < 0) throw RuntimeError(path + ": the image has no R, G, B channels to write");
  std::vector<unsigned char> pixels(size_t(image.width) * size_t(image.height) * 3);
  const size_t n = image.channelCount();
  const size_t offsets[3] = {size_t(r), size_t(g), size_t(b)};
  for (size_t i = 0, count = size_t(image.width) * size_t(image.height); i < count; ++i)
    for (size_t c = 0; c < 3; ++c) {
      const float v = encode(image.pixels[i * n + offsets[c]]);
      pixels[i * 3 + c] = (unsigned char)std::lround(std::clamp(std::isfinite(v) ? v : 0.0f, 0.0f, 1.0f) * 255.0f);
    }
  detail::oiioModule().writeRgb8(path, image.width, image.height, pixels.data());
}

}  // namespace

void writePreview(const Image& image, const std::string& path) { writeRgb8(image, path, displayFromLinear); }

void writeDisplayImage(const Image& display, const std::string& path) {
  writeRgb8(display, path, [](float v) { return v; });
}

void loadImageModule() { detail::oiioModule(); }

Image colourBarImage(Colormap map, float low, float high, const std::string& title) {
  return detail::oiioModule().colourBarImage(map, low, high, title);
}

}  // namespace geri
