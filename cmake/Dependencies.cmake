# Every dependency is a Debian 12 package (tools/install-deps installs them).
find_package(embree 3.13 CONFIG REQUIRED)       # target `embree`
find_package(Imath CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(OpenImageIO 2.4 CONFIG REQUIRED)
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
find_package(nanoflann 1.4 CONFIG REQUIRED)  # header-only k-d tree, included in geometry/src/spatial/point_kd_tree.cpp only
find_package(CLI11 CONFIG REQUIRED)
find_package(draco 1.5 CONFIG REQUIRED)          # target `draco::draco`: KHR_draco_mesh_compression
find_package(meshoptimizer CONFIG REQUIRED)     # target `meshoptimizer::meshoptimizer`: EXT_meshopt_compression
if(GERI_BUILD_TESTS)
  find_package(doctest CONFIG REQUIRED)
endif()

# Debian's OpenImageIO target names /usr/include/opencv4, which the package does not ship;
# CMake's generate step fails on a missing include directory, so drop it.
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
  if(dirs)
    list(FILTER dirs EXCLUDE REGEX "opencv4")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${dirs}")
  endif()
endforeach()

# Debian's OpenSubdivConfig.cmake references static libraries the package lacks;
# make the imported target from the shared CPU library by hand.
find_path(OPENSUBDIV_INCLUDE_DIR opensubdiv/version.h REQUIRED)
find_library(OPENSUBDIV_CPU_LIBRARY osdCPU REQUIRED)
if(NOT TARGET OpenSubdiv::osdCPU)
  add_library(OpenSubdiv::osdCPU SHARED IMPORTED)
  set_target_properties(OpenSubdiv::osdCPU PROPERTIES
    IMPORTED_LOCATION "${OPENSUBDIV_CPU_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OPENSUBDIV_INCLUDE_DIR}")
endif()

# xxHash (libxxhash-dev): no CMake config, a pkg-config file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
