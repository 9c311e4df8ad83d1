# The command-line tool and the replay/scenario code around it.
add_library(manipcd_sim STATIC scenario.cpp trajectory.cpp output_file.cpp)
target_include_directories(manipcd_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(manipcd_sim PUBLIC manipcd PRIVATE manipcd_warnings)
target_compile_definitions(manipcd_sim PRIVATE
  MANIPCD_SOURCE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  MANIPCD_INSTALL_ASSETS_DIR="${CMAKE_INSTALL_PREFIX}/share/manipcd/assets")

add_executable(manipcd_cli main.cpp cmd_check.cpp cmd_info.cpp)
set_target_properties(manipcd_cli PROPERTIES OUTPUT_NAME manipcd)
target_link_libraries(manipcd_cli PRIVATE manipcd_sim manipcd_warnings CLI11::CLI11
                      nlohmann_json::nlohmann_json Threads::Threads)
install(TARGETS manipcd_cli RUNTIME DESTINATION bin)
