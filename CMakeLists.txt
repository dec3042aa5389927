cmake_minimum_required(VERSION 3.22)
project(geri VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GERI_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(GERI_BUILD_TESTS "Build the test suite" ON)
option(GERI_BUILD_BENCHMARKS "Build the benchmarks" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(cmake/Dependencies.cmake)
include(cmake/Warnings.cmake)
include(cmake/Fuzz.cmake)

# In the order they depend on each other: the pipeline's data flow (docs/architecture.md).
add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(animation)
add_subdirectory(imageio)
add_subdirectory(scene)
add_subdirectory(renderer)
add_subdirectory(compare)
add_subdirectory(tools)

# The README and docs/ side by side under share/doc/geri, so the README's links to docs/ hold.
include(GNUInstallDirs)
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

if(GERI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GERI_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
