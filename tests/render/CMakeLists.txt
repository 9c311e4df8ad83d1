manipcd_add_test(test_render test_image.cpp test_scene_view.cpp test_osmesa_renderer.cpp
                 test_line_plot.cpp)
target_link_libraries(test_render PRIVATE manipcd_render)
# The text and plot tests once more with the default font missing, as on a machine without
# fonts-dejavu-core: everything falls back to the bitmap font.
gtest_discover_tests(test_render TEST_PREFIX "NoFont." TEST_FILTER "Text.*:LinePlot.*"
  DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  PROPERTIES TIMEOUT 600 ENVIRONMENT "MANIPCD_FONT=/nonexistent/manipcd-no-font.ttf")
