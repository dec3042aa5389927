# The `geri` command line.
add_executable(geri main.cpp render_command.cpp render_options.cpp farm_command.cpp subprocess.cpp diff_command.cpp mesh_command.cpp mesh_compare_command.cpp frame_list.cpp version.cpp progress.cpp interrupt.cpp)
target_link_libraries(geri PRIVATE geri_renderer geri_imageio geri_compare CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(geri PRIVATE GERI_VERSION="${PROJECT_VERSION}")
set_target_properties(geri PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
geri_target_defaults(geri)
