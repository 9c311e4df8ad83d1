# Minimal programs for users of the library. Built with the project (so CI builds them).
add_executable(manipcd_bullet_example bullet_example.cpp)
target_link_libraries(manipcd_bullet_example PRIVATE manipcd_bullet_ext manipcd_warnings)
