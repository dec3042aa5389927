# The renderer: Embree scene, camera, sampling and the Phong shader.
add_library(geri_renderer STATIC
  src/camera.cpp
  src/embree_scene.cpp
  src/render.cpp
  src/object_light.cpp
)
target_include_directories(geri_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(geri_renderer PUBLIC geri_scene PRIVATE embree TBB::tbb)
geri_target_defaults(geri_renderer)
