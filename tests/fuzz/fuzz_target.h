// What every fuzz target shares. A target is written once:
//
//   GERI_FUZZ_TARGET(fuzz_obj)(const uint8_t* data, size_t size) { ... }
//
// and becomes LLVMFuzzerTestOneInput in its libFuzzer executable (GERI_FUZZ=ON), or, in
// geri_fuzz_replay (GERI_FUZZ_REPLAY defined), a function registered under its name that
// replay_main.cpp feeds the corpus and regression files to.
#pragma once

#include "geri/core/error.h"

#include <cstddef>
#include <cstdint>
#include <string>

namespace geri::fuzz {

using TargetFunction = int (*)(const uint8_t* data, size_t size);

#ifdef GERI_FUZZ_REPLAY
bool registerTarget(const char* name, TargetFunction function);
#define GERI_FUZZ_TARGET(name)                                                               \
  static int fuzzTarget_##name(const uint8_t* data, size_t size);                            \
  [[maybe_unused]] static const bool registered_##name =                                     \
      ::geri::fuzz::registerTarget(#name, &fuzzTarget_##name);                               \
  static int fuzzTarget_##name
#else
#define GERI_FUZZ_TARGET(name) extern "C" int LLVMFuzzerTestOneInput
#endif

// A directory of this process's own, created on first use and removed at exit, for the files
// the readers that only take a path are given.
const std::string& scratchDir();

// Writes `size` bytes to `name` inside scratchDir() and returns the file's path.
std::string writeScratchFile(const std::string& name, const uint8_t* data, size_t size);

// Runs `body`; the errors bad input is expected to cause (InputError, RuntimeError) are the
// reader saying no and are swallowed. Anything else escapes: libFuzzer reports an uncaught
// exception as a crash, and the replay reports it with the input's name.
template <class Body>
void expectOnlyInputErrors(Body body) {
  try {
    body();
  } catch (const InputError&) {
  } catch (const RuntimeError&) {
  }
}

}  // namespace geri::fuzz
