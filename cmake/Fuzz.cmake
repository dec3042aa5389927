# libFuzzer targets (tests/fuzz): with GERI_FUZZ=ON every target is compiled with coverage
# instrumentation and address/undefined sanitizers, and one executable per fuzz target is built.
# Needs clang (gcc has no libFuzzer): CC=clang CXX=clang++ cmake -DGERI_FUZZ=ON ...
# The same target sources also build, without libFuzzer, into geri_fuzz_replay (tests/fuzz),
# which the normal test suite runs over the corpora and the regression inputs.
option(GERI_FUZZ "Build the libFuzzer targets (clang only)" OFF)

if(GERI_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GERI_FUZZ needs clang (libFuzzer); configure with CXX=clang++")
  endif()
  # fuzzer-no-link: coverage instrumentation without libFuzzer's main, so libraries and the
  # ordinary executables still link. UBSan findings abort, or libFuzzer would not notice them.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  if(NOT GERI_BUILD_TESTS)
    # tests/CMakeLists.txt adds tests/fuzz itself when the tests are built.
    # (The libraries it links are defined later; CMake resolves target names at generation.)
    add_subdirectory(${CMAKE_SOURCE_DIR}/tests/fuzz ${CMAKE_BINARY_DIR}/tests/fuzz)
  endif()
endif()
