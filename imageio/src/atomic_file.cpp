#include "atomic_file.h"

#include "geri/core/error.h"

#include <unistd.h>

#include <filesystem>

namespace geri::detail {

namespace fs = std::filesystem;

std::string shortHostName() {
  char host[256] = "";
  if (::gethostname(host, sizeof host - 1) != 0) return "";
  std::string name = host;
  return name.substr(0, name.find('.'));
}

std::string temporaryBeside(const std::string& path) {
  const fs::path target(path);
  const std::string host = shortHostName();
  fs::path tmp = target.parent_path() / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) +
                                         (host.empty() ? "" : "@" + host));
  tmp += target.extension();
  return tmp.string();
}

void writeAtomically(const std::string& path, const std::function<std::string(const std::string& temporary)>& write) {
  const fs::path target(path);
  std::error_code ec;
  if (!target.parent_path().empty()) fs::create_directories(target.parent_path(), ec);
  if (ec) throw RuntimeError(path + ": cannot create folder " + target.parent_path().string() + ": " + ec.message());
  const std::string tmp = temporaryBeside(path);
  std::string why;
  try {
    why = write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  if (!why.empty()) {
    fs::remove(tmp, ec);
    throw RuntimeError(path + ": cannot write image: " + why);
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw RuntimeError(path + ": cannot move the finished image into place: " + ec.message());
  }
}

}  // namespace geri::detail
