# Scene loading: the JSON scene format into a Scene, meshes through the geometry stage.
add_library(geri_scene STATIC
  src/json_document.cpp
  src/load_scene.cpp
  src/sections/render_section.cpp
  src/sections/camera_section.cpp
  src/sections/materials_section.cpp
  src/sections/lights_section.cpp
  src/sections/objects_section.cpp
  src/sections/animation_section.cpp
  src/geometry_stage.cpp
  src/geometry_ops.cpp
  src/height_field.cpp
  src/motion.cpp
  src/frame.cpp
  src/object_mesh.cpp
  src/gltf_import.cpp
  src/gltf_nodes.cpp
  src/gltf_animation.cpp
  src/gltf_materials.cpp
  src/gltf_lights_cameras.cpp
  src/geometry_cache.cpp
  src/geometry_ops_pixel_measure.cpp
)
target_include_directories(geri_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The scene file's sections (src/sections/) include the loader's private headers from src/.
target_include_directories(geri_scene PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Displacement textures are read through geri_imageio's image reader (src/height_field.cpp);
# tinygltf only for the glTF import (src/gltf_*.cpp); xxHash for the geometry cache's keys and
# checksums.
target_link_libraries(geri_scene PUBLIC geri_geometry geri_animation
  PRIVATE geri_imageio nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF PkgConfig::XXHASH)
geri_target_defaults(geri_scene)

# The module's private headers (the geometry cache, the pixel measure, the glTF importer) for the
# tests and fuzz targets that drive those pieces directly. Nothing else links it.
add_library(geri_scene_internal INTERFACE)
target_include_directories(geri_scene_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(geri_scene_internal INTERFACE geri_scene)
