manipcd_add_test(test_collision test_checker.cpp)
manipcd_add_test(test_fast_path test_fast_path.cpp)
# The fast path's private stages (index, flattened chain) are tested directly.
target_include_directories(test_fast_path PRIVATE ${PROJECT_SOURCE_DIR}/src)
manipcd_add_test(test_swept test_swept.cpp)
# Distance queries (issue 8); the CLI part runs the built tool.
manipcd_add_test(test_distance test_distance.cpp)
target_link_libraries(test_distance PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_distance PRIVATE MANIPCD_CLI="$<TARGET_FILE:manipcd_cli>")
add_dependencies(test_distance manipcd_cli)
# The exact narrow phase against the LP, clipping, ray parity and FCL (issue 12).
if(MANIPCD_HAVE_FCL)
  manipcd_add_test(test_narrow_phase test_narrow_phase.cpp)
  target_include_directories(test_narrow_phase PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(test_narrow_phase PRIVATE fcl manipcd_referee)
endif()
# Point-cloud obstacles against brute force, and updatePointCloud against a fresh checker (issue 15).
manipcd_add_test(test_point_cloud test_point_cloud.cpp)
target_include_directories(test_point_cloud PRIVATE ${PROJECT_SOURCE_DIR}/src)
# The batch path's SIMD lanes against check() per row, every width the CPU runs (issue 15).
manipcd_add_test(test_batch_lanes test_batch_lanes.cpp)
target_include_directories(test_batch_lanes PRIVATE ${PROJECT_SOURCE_DIR}/src)
