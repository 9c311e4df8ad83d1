manipcd_add_test(test_render test_image.cpp test_scene_view.cpp test_osmesa_renderer.cpp
                 test_line_plot.cpp)
target_link_libraries(test_render PRIVATE manipcd_render)
