// Image files: writing rendered images (the EXR with every channel, a display-referred
// preview) and reading any image for comparison. Writes go to a temporary file in the target folder and renamed into place, so a
// failed or interrupted write never leaves a partial image under the final name.
#pragma once

#include "geri/core/colormap.h"
#include "geri/core/image.h"
#include "geri/core/pixel_type.h"

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace geri {

// What a rendered frame's EXR header says of how it was made: OpenEXR's standard attributes
// where there is one (worldToCamera, worldToNDC), pbrt-v4's renderTimeSeconds, and `geri:` keys
// for the rest (docs/scene-format.md, "Output").
struct ExrFrameHeader {
  bool hasCamera = false;
  std::array<double, 16> worldToCamera{}, worldToNdc{};  // row-major, for column vectors (p′ = M·p)
  double renderSeconds = -1;                            // negative: not written
  int samplesPerPixel = 0;                              // 0: not written, nor the keys below
  uint64_t seed = 0;
  int frame = 0;
  double frameSeconds = 0;  // the frame's time in the animation
  std::string sceneHash;    // of the scene, the files it names and the build (16 hex digits)
  // Further string attributes, (name, value), written as given (the Cryptomatte keys, say). Read
  // back: every string attribute of the file but compression, Software, DateTime and those with
  // a "prefix:" namespace (oiio:, geri:, openexr:...).
  std::vector<std::pair<std::string, std::string>> stringAttributes;
};

// Writes all channels of `image` as a scanline OpenEXR (ZIP compressed). Colour and normal
// channels take `pixelType`; Z, objectId and the Cryptomatte channels are always 32-bit float
// (half cannot hold depth or ids exactly; alwaysFloatChannel() in core/builtin_aovs.h). `software` is the Software attribute ("geri 0.1.0"). Creates
// missing parent folders. Throws RuntimeError on failure.
void writeExr(const Image& image, const std::string& path, ExrPixelType pixelType,
              const ExrFrameHeader& header = {}, const std::string& software = "geri");

// The header writeExr() wrote at `path`, as far as the file has it (fields it lacks keep their
// defaults: hasCamera false, samplesPerPixel 0, sceneHash ""); also the Software attribute.
// Throws InputError when the file cannot be read as an image.
ExrFrameHeader readExrFrameHeader(const std::string& path, std::string* software = nullptr);

// The geri:sceneHash of the EXR at `path` ("" when it has none or cannot be read).
std::string exrSceneHash(const std::string& path);

// Every image is written to a hidden temporary beside its path, ".<stem>.tmp<pid>@<host><ext>",
// and renamed into place when complete.
struct ImageTemporary {
  std::string path;
  long pid = 0;
  std::string host;  // the writer's machine (its name up to the first dot); empty in older names
};
// The temporaries of `path` there are now: files being written, or left by a writer that died.
std::vector<ImageTemporary> imageTemporaries(const std::string& path);
// Removes the temporaries of `path` whose writing process no longer exists (killed by SIGKILL,
// say); those of running processes stay, and so do those written on other machines (a shared
// folder), whose processes cannot be seen from here.
void removeStaleTemporaries(const std::string& path);

// Writes the R, G, B channels of an image whose values are already display-encoded in [0, 1]
// (a heat map, a contact sheet) as 8 bits per channel, in the format the extension names.
void writeDisplayImage(const Image& display, const std::string& path);

// Writes R, G, B as an 8-bit sRGB PNG (or any format OpenImageIO knows by the extension),
// tone-mapped by displayFromLinear().
void writePreview(const Image& image, const std::string& path);

// A colour-bar legend for a false-colour view: the map from `low` (bottom) to `high` (top)
// with five labelled ticks and `title` above, display-encoded for writeDisplayImage(). Labels
// use the DejaVu Sans font (Debian's fonts-dejavu-core); throws RuntimeError when they cannot
// be drawn.
Image colourBarImage(Colormap map, float low, float high, const std::string& title);

// How the values of an image file relate to light.
enum class PixelEncoding {
  Linear,  // floating-point files (EXR, HDR...): scene-linear values
  SRGB,    // 8- and 16-bit files (PNG, JPEG, TIFF...): display-encoded, 0..1
};

// Reads every channel of the first subimage of `path` (any format OpenImageIO reads) as float,
// with the file's channel names (unnamed channels are called R, G, B, A as OpenImageIO does).
// Throws InputError naming the file when it is missing or unreadable.
Image readImage(const std::string& path, PixelEncoding* encoding = nullptr);

// Loads what previews, textures, legends, warps and non-EXR images are read and written with
// (OpenImageIO, as a module loaded on first need; a render that uses none of them never loads
// it), so that a broken installation fails before a long render rather than after it. Throws
// RuntimeError naming where the module was looked for.
void loadImageModule();

// The preview's tone curve on one linear value: identity up to 0.8, then an exponential
// shoulder that approaches 1 (continuous in value and slope), then srgbFromLinear (core/srgb.h).
float displayFromLinear(float linear);

}  // namespace geri
