# Image comparison: error figures (through OpenImageIO's ImageBufAlgo, in imageio's OpenImageIO
# module) and FLIP.
add_library(geri_compare STATIC src/compare.cpp src/flip.cpp)
target_include_directories(geri_compare PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(geri_compare PUBLIC geri_core PRIVATE geri_imageio_internal TBB::tbb)
geri_target_defaults(geri_compare)

# FLIP's internal stages (src/flip_internal.h) for the tests that check them one by one.
add_library(geri_compare_internal INTERFACE)
target_include_directories(geri_compare_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(geri_compare_internal INTERFACE geri_compare)
