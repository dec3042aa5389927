#include "fuzz_target.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <unistd.h>

namespace geri::fuzz {

namespace {

std::filesystem::path makeScratchDir() {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("geri-fuzz-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // Embedded glTF images are cached under XDG_CACHE_HOME (scene/src/gltf_import.cpp): keep
  // them in the scratch directory rather than in the user's cache.
  ::setenv("XDG_CACHE_HOME", (dir / "cache").c_str(), 1);
  std::atexit([] {
    std::error_code ec;
    std::filesystem::remove_all(scratchDir(), ec);
  });
  return dir;
}

}  // namespace

const std::string& scratchDir() {
  // Never destroyed: the exit handler that removes the directory still needs its name.
  static const std::string* dir = new std::string(makeScratchDir().string());
  return *dir;
}

std::string writeScratchFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = scratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  if (!out) std::abort();  // the harness itself failed, not the code under test
  return path;
}

}  // namespace geri::fuzz
