# One test binary (each process pays ~0.3 s of shared-library start-up), registered as one
# ctest entry per test suite so failures still point at an area.
add_executable(geri_tests
  main.cpp
  test_transform.cpp
  test_mesh_ops.cpp
  test_scene_loader.cpp
  test_camera.cpp
  test_phong.cpp
  test_ray_offset.cpp
  test_render_analytic.cpp
  test_image_output.cpp
  test_textures.cpp
  test_animation.cpp
  test_sequence.cpp
  test_gltf.cpp
  test_gltf_materials.cpp
  test_exr_header.cpp
  test_crop.cpp
  test_sampling.cpp
  test_bvh_layout.cpp
  test_render_limits.cpp
  test_hostile_input.cpp
  test_curves.cpp
  test_geometry_cache.cpp
  test_geometry_op_options.cpp
  test_vertex_colors.cpp
  test_scene_schema.cpp
  test_cryptomatte.cpp
  test_warp.cpp
  test_npr.cpp
  geometry/test_mesh_io.cpp
  geometry/test_mesh_files.cpp
  geometry/test_obj_parse.cpp
  geometry/test_gltf_compressed.cpp
  geometry/test_halfedge_mesh.cpp
  geometry/test_mesh_write.cpp
  geometry/test_butterfly.cpp
  geometry/test_subdivide.cpp
  geometry/test_pipeline.cpp
  geometry/test_simplify.cpp
  geometry/test_remesh.cpp
  geometry/test_surface_compare.cpp
  geometry/test_curvature.cpp
  geometry/test_displace.cpp
  geometry/test_patches.cpp
  geometry/test_reconstruct.cpp
  geometry/test_vertex_adjacency.cpp
  geometry/test_smooth.cpp
  test_compare.cpp
  compare/test_flip.cpp
)
# tinyobjloader: test_obj_parse.cpp compares geri's OBJ parser with it.
target_link_libraries(geri_tests PRIVATE geri_renderer_internal geri_imageio geri_compare geri_animation geri_geometry_internal geri_scene_internal geri_compare_internal doctest::doctest OpenImageIO::OpenImageIO tinyobjloader::tinyobjloader)
target_include_directories(geri_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(geri_tests PRIVATE GERI_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
                                              GERI_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                              GERI_BINARY="$<TARGET_FILE:geri>" GERI_VERSION="${PROJECT_VERSION}")
# exr_header runs the geri binary.
add_dependencies(geri_tests geri)
geri_target_defaults(geri_tests)

# One ctest entry per doctest suite, one suite per line (a new suite is a one-line change).
set(GERI_TEST_SUITES
  transform
  mesh_ops
  halfedge_mesh
  mesh_io
  mesh_files
  obj_parse
  scene_loader
  camera
  phong
  ray_offset
  render_analytic
  image_output
  textures
  compare
  flip
  subdivide
  butterfly
  mesh_write
  pipeline
  surface_compare
  simplify
  remesh
  curvature
  displace
  animation
  sequence
  gltf
  gltf_materials
  exr_header
  render_limits
  hostile_input
  gltf_compressed
  curves
  patches
  reconstruct
  geometry_cache
  vertex_colors
  crop
  sampling
  bvh_layout
  scene_schema
  cryptomatte
  warp
  npr
  smooth
)
foreach(suite ${GERI_TEST_SUITES})
  add_test(NAME unit.${suite} COMMAND geri_tests --test-suite=${suite} --no-version)
  set_tests_properties(unit.${suite} PROPERTIES LABELS unit)
endforeach()

add_test(NAME unit.geometry_ops COMMAND geri_tests --test-suite=geometry_ops --no-version)
set_tests_properties(unit.geometry_ops PROPERTIES LABELS unit)

include(cli_tests.cmake)
# geri mesh remesh: the fandisk to about 3000 faces, and a value out of range.
add_test(NAME cli.mesh.remesh COMMAND geri mesh remesh ${MESHES}/fandisk.off ${CLI_OUT}/fandisk-remeshed.ply --target-faces 3000 --iterations 3)
set_tests_properties(cli.mesh.remesh PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "remesh \\(3000 faces, 3 iterations\\): 14454 -> [0-9]+ faces")
geri_cli_mesh_bad(remesh-angle "--feature-angle: value 200 is out of range; expected in \\(0, 180\\)"
                  remesh ${MESHES}/bunny.off ${CLI_OUT}/never.ply --feature-angle 200)
include(farm.cmake)
include(reference_tests.cmake)
add_subdirectory(fuzz)
