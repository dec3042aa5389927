#include "oiio_module.h"

#include "geri/core/error.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace geri::detail {

namespace {

namespace fs = std::filesystem;

// Where the module may be, in order: $GERI_OIIO_MODULE, the install layout relative to the
// running program (GERI_OIIO_MODULE_FROM_BIN, e.g. ../lib/geri/libgeri-oiio.so), and the build
// tree's copy (GERI_OIIO_MODULE_BUILT), for the tests, benchmarks and fuzzers run from it.
std::vector<std::string> candidates() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("GERI_OIIO_MODULE"); env && *env) {
    paths.emplace_back(env);
    return paths;  // named explicitly: no other is tried
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) paths.push_back((self.parent_path() / GERI_OIIO_MODULE_FROM_BIN).lexically_normal().string());
  paths.emplace_back(GERI_OIIO_MODULE_BUILT);
  return paths;
}

const OiioModule* load() {
  std::string tried;
  for (const std::string& path : candidates()) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      tried += "\n  " + path + ": not there";
      continue;
    }
    // Never closed: the textures and headers it makes live as long as the program.
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = ::dlerror();
      tried += "\n  " + path + ": " + (why ? why : "cannot be loaded");
      continue;
    }
    using Entry = const OiioModule* (*)(int);
    auto entry = reinterpret_cast<Entry>(::dlsym(handle, "geri_oiio_module"));
    const OiioModule* module = entry ? entry(kOiioModuleInterface) : nullptr;
    if (module) return module;
    tried += "\n  " + path + ": not a module of this geri build";
  }
  throw RuntimeError("cannot load geri's OpenImageIO module (needed for PNG, textures, non-EXR images, legends, "
                     "warps and comparisons); it is installed with geri, or named by GERI_OIIO_MODULE. Tried:" +
                     tried);
}

}  // namespace

const OiioModule& oiioModule() {
  static const OiioModule* module = load();  // C++ makes this once, thread-safely; a failure retries
  return *module;
}

}  // namespace geri::detail
