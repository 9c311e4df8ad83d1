manipcd_add_test(test_bullet test_bullet_extension.cpp test_validation.cpp)
target_link_libraries(test_bullet PRIVATE manipcd_bullet_ext manipcd_validation manipcd_plot)
target_compile_definitions(test_bullet PRIVATE
  MANIPCD_BULLET_EXAMPLE="$<TARGET_FILE:manipcd_bullet_example>"
  MANIPCD_CLI="$<TARGET_FILE:manipcd_cli>")
add_dependencies(test_bullet manipcd_bullet_example manipcd_cli)
