# The `geri` command line.
add_executable(geri main.cpp render_command.cpp background_job.cpp render_options.cpp farm_command.cpp assemble_command.cpp warp_command.cpp subprocess.cpp diff_command.cpp mesh_command.cpp mesh_compare_command.cpp frame_list.cpp version.cpp progress.cpp interrupt.cpp)
target_link_libraries(geri PRIVATE geri_renderer geri_imageio geri_compare CLI11::CLI11 nlohmann_json::nlohmann_json
                                   PkgConfig::XXHASH)
target_compile_definitions(geri PRIVATE GERI_VERSION="${PROJECT_VERSION}")
set_target_properties(geri PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
geri_target_defaults(geri)

# Installed: the binary, its man page (from --help, by help2man; tools/install-deps installs it)
# and, from the root CMakeLists.txt, the README, the licence and docs/.
include(GNUInstallDirs)
install(TARGETS geri RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
find_program(HELP2MAN_PROGRAM help2man)
# The sanitized and fuzzing builds are for tests: no man page there (an instrumented geri would
# have to run at build time).
if(HELP2MAN_PROGRAM AND NOT GERI_SANITIZE AND NOT GERI_FUZZ)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/geri.1
    COMMAND ${CMAKE_COMMAND} -DGERI=$<TARGET_FILE:geri> -DHELP2MAN=${HELP2MAN_PROGRAM}
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/geri.1 -P ${CMAKE_CURRENT_SOURCE_DIR}/man_page.cmake
    DEPENDS geri ${CMAKE_CURRENT_SOURCE_DIR}/man_page.cmake
    COMMENT "Writing the man page geri.1" VERBATIM)
  add_custom_target(geri_man_page ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/geri.1)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/geri.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
elseif(NOT HELP2MAN_PROGRAM)
  message(WARNING "help2man not found (tools/install-deps installs it): no man page is built or installed")
endif()
