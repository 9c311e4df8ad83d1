manipcd_add_test(test_sim test_trajectory.cpp test_cli.cpp test_run.cpp test_camera_file.cpp)
target_compile_definitions(test_sim PRIVATE MANIPCD_CLI="$<TARGET_FILE:manipcd_cli>")
add_dependencies(test_sim manipcd_cli)
# The catalogue of bad inputs, run through the built tool (issue 7).
manipcd_add_test(test_bad_inputs test_bad_inputs.cpp)
target_compile_definitions(test_bad_inputs PRIVATE MANIPCD_CLI="$<TARGET_FILE:manipcd_cli>")
add_dependencies(test_bad_inputs manipcd_cli)
# A second robot (assets/robots/arm7, package:// meshes) end to end through the tool (issue 8).
manipcd_add_test(test_second_robot test_second_robot.cpp)
target_link_libraries(test_second_robot PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_second_robot PRIVATE MANIPCD_CLI="$<TARGET_FILE:manipcd_cli>")
add_dependencies(test_second_robot manipcd_cli)

# manipcd bench in its short (smoke) mode: runs, verdicts agree, outputs parse.
manipcd_add_test(test_bench test_bench.cpp)
target_link_libraries(test_bench PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_bench PRIVATE MANIPCD_CLI="$<TARGET_FILE:manipcd_cli>")
add_dependencies(test_bench manipcd_cli)

# The physics replay (manipcd run --dynamics): multibody vs FK, pushing, blocking, bad masses.
manipcd_add_test(test_dynamics test_dynamics.cpp)
target_link_libraries(test_dynamics PRIVATE manipcd_bullet_ext)
