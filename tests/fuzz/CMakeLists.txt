# Fuzz targets: one source per target, built two ways.
#  - GERI_FUZZ=ON (clang, cmake/Fuzz.cmake): one libFuzzer executable per target; tools/fuzz runs them.
#  - With the tests: all targets in geri_fuzz_replay, which runs each target over its seed corpus
#    and the inputs that once broke it (ctest -L fuzz).
set(GERI_FUZZ_TARGETS fuzz_scene fuzz_obj fuzz_ply fuzz_gltf fuzz_mesh_ops fuzz_geometry_cache fuzz_stl)

function(geri_fuzz_target_setup target)
  # fuzz_gltf and fuzz_geometry_cache call the scene module's private glTF importer and cache
  # reader directly (geri_scene_internal).
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE geri_scene_internal geri_geometry)
  geri_target_defaults(${target})
endfunction()

if(GERI_FUZZ)
  foreach(name ${GERI_FUZZ_TARGETS})
    add_executable(${name} ${name}.cpp fuzz_support.cpp)
    geri_fuzz_target_setup(${name})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

if(GERI_BUILD_TESTS)
  list(TRANSFORM GERI_FUZZ_TARGETS APPEND .cpp OUTPUT_VARIABLE target_sources)
  add_executable(geri_fuzz_replay replay_main.cpp fuzz_support.cpp ${target_sources})
  geri_fuzz_target_setup(geri_fuzz_replay)
  target_compile_definitions(geri_fuzz_replay PRIVATE GERI_FUZZ_REPLAY)
  foreach(name ${GERI_FUZZ_TARGETS})
    add_test(NAME fuzz.replay.${name}
             COMMAND geri_fuzz_replay ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(fuzz.replay.${name} PROPERTIES LABELS fuzz TIMEOUT 60)
  endforeach()
endif()
