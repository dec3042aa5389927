// geri_fuzz_replay TARGET DIR...: feeds every file under the directories to the fuzz target
// TARGET, as libFuzzer would, but without it (gcc builds, CI). Fails (exit 1) when anything
// other than InputError or RuntimeError escapes, naming the file.
#include "fuzz_target.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace geri::fuzz {

namespace {

std::map<std::string, TargetFunction>& targets() {
  static std::map<std::string, TargetFunction> registry;
  return registry;
}

}  // namespace

bool registerTarget(const char* name, TargetFunction function) {
  targets()[name] = function;
  return true;
}

}  // namespace geri::fuzz

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const auto& targets = geri::fuzz::targets();
  if (argc < 2 || !targets.count(argv[1])) {
    std::fprintf(stderr, "usage: %s TARGET DIR...; targets:", argv[0]);
    for (const auto& [name, function] : targets) std::fprintf(stderr, " %s", name.c_str());
    std::fprintf(stderr, "\n");
    return 2;
  }
  const geri::fuzz::TargetFunction target = targets.at(argv[1]);
  std::vector<fs::path> inputs;
  for (int i = 2; i < argc; ++i) {
    std::error_code ec;
    if (!fs::is_directory(argv[i], ec)) continue;  // a target may have no regressions yet
    for (const auto& entry : fs::recursive_directory_iterator(argv[i]))
      if (entry.is_regular_file() && entry.path().filename() != "README.md") inputs.push_back(entry.path());
  }
  std::sort(inputs.begin(), inputs.end());
  int failures = 0;
  for (const fs::path& input : inputs) {
    std::ifstream in(input, std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      target(bytes.data(), bytes.size());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: unexpected %s\n", input.c_str(), e.what());
      ++failures;
    } catch (...) {
      std::fprintf(stderr, "%s: unexpected exception of unknown type\n", input.c_str());
      ++failures;
    }
  }
  std::printf("%s: %zu inputs, %d failed\n", argv[1], inputs.size(), failures);
  if (inputs.empty()) {
    std::fprintf(stderr, "no inputs found; expected a corpus directory\n");
    return 1;
  }
  return failures == 0 ? 0 : 1;
}
