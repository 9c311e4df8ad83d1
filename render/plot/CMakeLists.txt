# A line-plot rasteriser with PNG output, for reports (validate's density study).
add_library(manipcd_plot STATIC line_plot.cpp)
target_include_directories(manipcd_plot PUBLIC ${MANIPCD_LAYER_DIR}/src/render)
target_link_libraries(manipcd_plot PUBLIC manipcd_core PRIVATE PNG::PNG manipcd_warnings)
