# Off-screen rendering of replays and the reports' plots, the render stage (manipcd_render): the
# abstract scene (scene_view), the one image type with its PNG codec (image), the one bitmap font,
# line plots (line_plot: bench's and validate's figures) and the one GL backend (OSMesa). Built
# without OSMesa the backend says it is unavailable. It draws what it is handed: it links
# collision (the Checker's results it colours) and nothing above. Headers are included as
# "render/..." (build tree only, not installed).
manipcd_add_stage(render)
manipcd_stage_private_headers(render render)
target_include_directories(manipcd_render PUBLIC ${MANIPCD_LAYER_DIR}/src/render)
target_sources(manipcd_render PRIVATE scene_view.cpp image.cpp bitmap_font.cpp
                                      line_plot.cpp)
if(MANIPCD_HAVE_OSMESA)
  target_sources(manipcd_render PRIVATE osmesa_renderer.cpp)
  target_link_libraries(manipcd_render PRIVATE PkgConfig::OSMesa)
else()
  target_sources(manipcd_render PRIVATE osmesa_renderer_stub.cpp)
endif()
target_link_libraries(manipcd_render PUBLIC manipcd_collision PRIVATE PNG::PNG)

