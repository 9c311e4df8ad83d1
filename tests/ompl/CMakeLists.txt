# OMPL adapters and planning (library level), and `manipcd plan` through the built tool.
manipcd_add_test(test_ompl test_adapters.cpp test_plan.cpp)
target_link_libraries(test_ompl PRIVATE manipcd_ompl)
manipcd_add_test(test_plan_cli test_plan_cli.cpp)
target_compile_definitions(test_plan_cli PRIVATE MANIPCD_CLI="$<TARGET_FILE:manipcd_cli>")
add_dependencies(test_plan_cli manipcd_cli)
