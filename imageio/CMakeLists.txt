# Image files: rendered frames' EXR written and their headers read (through OpenEXR), previews,
# any image read (compared images, height maps), textures prepared and sampled, warps, crops
# assembled. It sees only geri_core: the scene loader and the renderer build on it, not the
# other way round.
#
# Everything that needs OpenImageIO is the module geri_oiio (oiio/, libgeri-oiio.so), loaded on
# first need (src/oiio_module.h): a process that never needs it never loads OpenImageIO's ~260
# shared libraries. It is found relative to the program as installed, else in the build tree.
include(GNUInstallDirs)
add_library(geri_imageio STATIC src/exr_file.cpp src/image_io.cpp src/image_reader.cpp src/exr_crops.cpp
                                src/textures.cpp src/warp.cpp src/atomic_file.cpp src/oiio_module_loader.cpp)
target_include_directories(geri_imageio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(geri_imageio PUBLIC geri_core PRIVATE OpenEXR::OpenEXR Imath::Imath nlohmann_json::nlohmann_json
                                                            TBB::tbb ${CMAKE_DL_LIBS})
geri_target_defaults(geri_imageio)

# The module, where `cmake --install` puts it (lib/geri beside bin/ under the prefix), and in
# the build tree at the same place relative to build/bin.
set(GERI_OIIO_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/geri)
add_library(geri_oiio MODULE oiio/module.cpp oiio/image_file.cpp oiio/colour_bar.cpp oiio/texture_system.cpp
                             oiio/resample.cpp oiio/exr_crops.cpp oiio/compare.cpp oiio/write_atomically.cpp
                             src/atomic_file.cpp)
set_target_properties(geri_oiio PROPERTIES OUTPUT_NAME geri-oiio PREFIX lib
                                           LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${GERI_OIIO_MODULE_DIR}
                                           CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(geri_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src
                                             ${CMAKE_CURRENT_SOURCE_DIR}/oiio)
target_link_libraries(geri_oiio PRIVATE geri_core OpenImageIO::OpenImageIO TBB::tbb)
geri_target_defaults(geri_oiio)
install(TARGETS geri_oiio LIBRARY DESTINATION ${GERI_OIIO_MODULE_DIR})

file(RELATIVE_PATH module_from_bin ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${GERI_OIIO_MODULE_DIR}/libgeri-oiio.so)
target_compile_definitions(geri_imageio PRIVATE GERI_OIIO_MODULE_FROM_BIN="${module_from_bin}"
                                                GERI_OIIO_MODULE_BUILT="$<TARGET_FILE:geri_oiio>")
# Whatever links imageio can load the module: it is built with it.
add_dependencies(geri_imageio geri_oiio)

# The module's interface, for compare (whose OpenImageIO figures are in the module too).
add_library(geri_imageio_internal INTERFACE)
target_include_directories(geri_imageio_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(geri_imageio_internal INTERFACE geri_imageio)
