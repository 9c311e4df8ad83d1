manipcd_add_test(test_sim test_trajectory.cpp test_cli.cpp)
target_compile_definitions(test_sim PRIVATE MANIPCD_CLI="$<TARGET_FILE:manipcd_cli>")
add_dependencies(test_sim manipcd_cli)
