#include "oiio_parts.h"

#include "geri/core/error.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/texture.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <sstream>
#include <unistd.h>
#include <vector>

namespace geri::oiio {

namespace fs = std::filesystem;

namespace {

struct TextureState {
  OIIO::TextureSystem* system = nullptr;
  struct Entry {
    OIIO::TextureSystem::TextureHandle* handle = nullptr;
    OIIO::TextureOpt options;
    int channels = 3;
  };
  std::vector<Entry> entries;
};

fs::path defaultCacheFolder() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "geri" / "textures";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "geri" / "textures";
  return fs::temp_directory_path() / "geri-textures";
}

OIIO::TextureOpt::Wrap wrapOf(TextureWrap w) {
  switch (w) {
    case TextureWrap::Repeat: return OIIO::TextureOpt::WrapPeriodic;
    case TextureWrap::Clamp: return OIIO::TextureOpt::WrapClamp;
    case TextureWrap::Mirror: return OIIO::TextureOpt::WrapMirror;
  }
  return OIIO::TextureOpt::WrapPeriodic;
}

// The MIP-mapped linear copy of one texture, made if missing; returns its path.
std::string preparedCopy(const Texture& texture, const fs::path& folder) {
  std::error_code ec;
  const auto size = fs::file_size(texture.path, ec);
  const auto time = fs::last_write_time(texture.path, ec).time_since_epoch().count();
  if (ec) throw InputError({texture.path, 0, 0, ""}, "cannot read texture: " + ec.message());
  std::ostringstream key;
  key << fs::absolute(texture.path).string() << '|' << size << '|' << time << '|' << texture.colour << "|v1";
  std::ostringstream name;
  name << std::hex << std::hash<std::string>()(key.str()) << ".exr";
  const fs::path out = folder / name.str();
  if (fs::exists(out, ec)) return out.string();

  OIIO::ImageBuf source(texture.path);
  if (!source.read(0, 0, true, OIIO::TypeDesc::FLOAT))
    throw InputError({texture.path, 0, 0, ""}, "cannot read texture image: " + source.geterror());
  const OIIO::TypeDesc stored = source.nativespec().format;  // as in the file, before the read converted it
  const bool storedLinear = stored == OIIO::TypeDesc::FLOAT || stored == OIIO::TypeDesc::HALF;
  OIIO::ImageBuf linear;
  const OIIO::ImageBuf* input = &source;
  if (texture.colour && !storedLinear) {
    // The sRGB transfer curve on the colour channels only (alpha stays as it is).
    const int colourChannels = std::min(source.nchannels(), 3);
    if (!OIIO::ImageBufAlgo::colorconvert(linear, source, "sRGB", "linear", false, "", "", nullptr,
                                          OIIO::ROI(source.roi().xbegin, source.roi().xend, source.roi().ybegin,
                                                    source.roi().yend, 0, 1, 0, colourChannels)))
      throw RuntimeError("cannot decode texture " + texture.path + " from sRGB: " + linear.geterror());
    input = &linear;
  }
  OIIO::ImageSpec config;
  config.tile_width = config.tile_height = 64;
  config.format = OIIO::TypeDesc::HALF;
  config.attribute("compression", "zip");
  fs::create_directories(folder, ec);
  // Written under a temporary name and renamed, so concurrent renders never read half a file.
  const fs::path temporary = folder / (name.str() + ".tmp" + std::to_string(::getpid()) + ".exr");
  if (!OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, *input, temporary.string(), config)) {
    fs::remove(temporary, ec);
    throw RuntimeError("cannot write the MIP-mapped copy of texture " + texture.path + " in " + folder.string() + ": " +
                       OIIO::geterror());
  }
  fs::rename(temporary, out, ec);
  if (ec) throw RuntimeError("cannot write " + out.string() + ": " + ec.message());
  return out.string();
}

// The scene's textures in one TextureSystem of their own.
class OiioTextures final : public TextureSampler {
 public:
  OiioTextures(const std::vector<Texture>& textures, const std::string& cacheFolder)
      : state_(std::make_unique<TextureState>()) {
    fs::path folder = cacheFolder.empty() ? defaultCacheFolder() : fs::path(cacheFolder);
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec && cacheFolder.empty()) {
      folder = fs::temp_directory_path() / "geri-textures";
      fs::create_directories(folder, ec);
    }
    if (ec) throw RuntimeError("cannot make the texture cache folder " + folder.string() + ": " + ec.message());
    state_->system = OIIO::TextureSystem::create(false);
    state_->system->attribute("automip", 0);
    for (const Texture& texture : textures) {
      const std::string path = preparedCopy(texture, folder);
      TextureState::Entry entry;
      entry.handle = state_->system->get_texture_handle(OIIO::ustring(path));
      const OIIO::ImageSpec* spec = entry.handle ? state_->system->imagespec(entry.handle, nullptr) : nullptr;
      if (!spec) throw InputError({texture.path, 0, 0, ""}, "cannot open texture: " + state_->system->geterror());
      entry.channels = std::min(spec->nchannels, 3);
      entry.options.swrap = wrapOf(texture.wrapU);  // s runs along u
      entry.options.twrap = wrapOf(texture.wrapV);  // t = 1 − v: each mode continues v as it does t
      state_->entries.push_back(entry);
    }
  }

  ~OiioTextures() override {
    if (state_ && state_->system) OIIO::TextureSystem::destroy(state_->system);
  }

  Vec3f sample(int index, float s, float t, float dsdx, float dtdx, float dsdy, float dtdy) const override {
    const TextureState::Entry& entry = state_->entries[size_t(index)];
    OIIO::TextureOpt options = entry.options;
    float rgb[3] = {0, 0, 0};
    state_->system->texture(entry.handle, nullptr, options, s, t, dsdx, dtdx, dsdy, dtdy, entry.channels, rgb);
    if (entry.channels == 1) rgb[1] = rgb[2] = rgb[0];  // grey
    return {rgb[0], rgb[1], rgb[2]};
  }

 private:
  std::unique_ptr<TextureState> state_;
};

}  // namespace

std::unique_ptr<TextureSampler> imageTextures(const std::vector<Texture>& textures, const std::string& cacheFolder) {
  return std::make_unique<OiioTextures>(textures, cacheFolder);
}

}  // namespace geri::oiio
