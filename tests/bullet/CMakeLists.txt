manipcd_add_test(test_bullet test_bullet_extension.cpp test_validation.cpp)
target_link_libraries(test_bullet PRIVATE manipcd_bullet_ext manipcd_validation manipcd_fcl_baseline)
target_compile_definitions(test_bullet PRIVATE
  MANIPCD_BULLET_EXAMPLE="$<TARGET_FILE:manipcd_bullet_example>"
  MANIPCD_CLI="$<TARGET_FILE:manipcd_cli>")
add_dependencies(test_bullet manipcd_bullet_example manipcd_cli)
# Distance queries against Bullet's GJK (issue 8).
manipcd_add_test(test_distance_gjk test_distance_gjk.cpp)
target_link_libraries(test_distance_gjk PRIVATE manipcd_bullet_ext)
# The batched GPU dispatcher against the plain one (issue 4); runs the fallback without a GPU.
manipcd_add_test(test_gpu_dispatcher test_gpu_dispatcher.cpp)
target_link_libraries(test_gpu_dispatcher PRIVATE manipcd_bullet_ext)
target_link_options(test_gpu_dispatcher PRIVATE -Wl,--as-needed)
