# The geometry stage: meshes, their readers, checks and the per-object pipeline.
add_library(geri_geometry STATIC
  src/mesh_ops.cpp
  src/halfedge_mesh.cpp
  src/shapes.cpp
  src/pipeline.cpp
  src/io/read_mesh.cpp
  src/io/read_obj.cpp
  src/io/read_ply.cpp
  src/io/read_off.cpp
  src/io/read_gltf.cpp
  src/io/gltf_layout.cpp
  src/io/gltf_primitive.cpp
  src/io/write_mesh.cpp
  src/subdivide.cpp
  src/butterfly.cpp
  src/simplify.cpp
  src/surface_compare.cpp
  src/curvature.cpp
  src/curvature_attributes.cpp
  src/curvature_fan.cpp
  src/curvature_mesh.cpp
  src/curvature_tensor.cpp
  src/curvature_fit.cpp
  src/curvature_affine.cpp
  src/curvature_affine_fit.cpp
  src/displace.cpp
  src/patches.cpp
  src/point_kd_tree.cpp
  src/reconstruct.cpp
)
target_include_directories(geri_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(geri_geometry PUBLIC geri_core PRIVATE tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF OpenSubdiv::osdCPU TBB::tbb nanoflann::nanoflann)
geri_target_defaults(geri_geometry)
