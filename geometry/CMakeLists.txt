# The geometry stage: meshes, their readers, checks and the per-object pipeline. Sources are
# grouped by family under src/; the private headers of one family are included from the others
# as "<family>/<header>.h" (src/ is a private include directory).
add_library(geri_geometry STATIC
  src/pipeline.cpp
  # mesh: the mesh types, their checks and conversions, built-in shapes
  src/mesh/mesh_ops.cpp
  src/mesh/halfedge_mesh.cpp
  src/mesh/shapes.cpp
  src/mesh/vertex_adjacency.cpp
  # io: one reader per format, the writer
  src/io/read_mesh.cpp
  src/io/read_obj.cpp
  src/io/obj_parse.cpp
  src/io/read_ply.cpp
  src/io/read_off.cpp
  src/io/read_stl.cpp
  src/io/read_gltf.cpp
  src/io/gltf_layout.cpp
  src/io/gltf_primitive.cpp
  src/io/gltf_draco.cpp
  src/io/gltf_meshopt.cpp
  src/io/write_mesh.cpp
  # spatial: nearest-point indices over triangles and points
  src/spatial/triangle_bvh.cpp
  src/spatial/point_kd_tree.cpp
  # subdivision: OpenSubdiv's schemes, modified Butterfly
  src/subdivision/subdivide.cpp
  src/subdivision/butterfly.cpp
  # simplification: QEM and DDEM edge collapse
  src/simplification/simplify.cpp
  # remeshing: isotropic remeshing
  src/remeshing/remesh.cpp
  # compare: Metro surface distance
  src/compare/surface_compare.cpp
  # curvature: the estimators and their per-vertex attributes
  src/curvature/curvature.cpp
  src/curvature/curvature_attributes.cpp
  src/curvature/curvature_fan.cpp
  src/curvature/curvature_mesh.cpp
  src/curvature/curvature_tensor.cpp
  src/curvature/curvature_fit.cpp
  src/curvature/curvature_affine.cpp
  src/curvature/curvature_affine_fit.cpp
  # surfaces: displacement, bicubic patches
  src/surfaces/displace.cpp
  src/surfaces/patches.cpp
  # reconstruction: point cloud to mesh
  src/reconstruction/reconstruct.cpp
  # fairing: Laplacian and Taubin smoothing
  src/fairing/smooth.cpp
)
target_include_directories(geri_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Draco statically, right after the files of libtinygltf and the libstb it needs: Debian's
# libdraco (.so and .a) carries a tinygltf and an stb of its own (for its glTF tools), a
# different build whose TinyGLTF::Load* would otherwise resolve geri's calls (and fail: it has
# no file-system callbacks). With both named first on the link line (by file, which CMake does
# not merge with the targets it moves later; libstb kept although nothing of geri calls it, so that
# its symbols count for libtinygltf), the linker takes only the decoder from the archive.
find_library(GERI_STB_LIBRARY NAMES stb REQUIRED)
target_link_libraries(geri_geometry PUBLIC geri_core PRIVATE tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF $<TARGET_FILE:TinyGLTF::TinyGLTF> -Wl,--push-state,--no-as-needed ${GERI_STB_LIBRARY} -Wl,--pop-state draco::draco_static meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json OpenSubdiv::osdCPU TBB::tbb nanoflann::nanoflann)
geri_target_defaults(geri_geometry)

# The library's private headers (src/<family>/*_internal.h, spatial/, common/) for the tests and
# benchmarks that check internal pieces on their own (point–triangle distance, the BVH, the k-d
# tree, the curvature estimators). Nothing else links it: the public API stays include/ alone.
add_library(geri_geometry_internal INTERFACE)
target_include_directories(geri_geometry_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(geri_geometry_internal INTERFACE geri_geometry)
