# Off-screen rendering of replays, the render stage (manipcd_render): the abstract scene
# (scene_view), images (PNG, bitmap text, grids) and the one GL backend (OSMesa). Built without
# OSMesa the backend says it is unavailable. It draws what it is handed: it links collision (the
# Checker's results it colours) and nothing above. plot/ (line plots for reports) is a separate
# library on core alone. Headers are included as "render/..." (build tree only, not installed).
manipcd_add_stage(render)
manipcd_stage_private_headers(render render)
target_include_directories(manipcd_render PUBLIC ${MANIPCD_LAYER_DIR}/src/render)
target_sources(manipcd_render PRIVATE scene_view.cpp image.cpp bitmap_font.cpp)
if(MANIPCD_HAVE_OSMESA)
  target_sources(manipcd_render PRIVATE osmesa_renderer.cpp)
  target_link_libraries(manipcd_render PRIVATE PkgConfig::OSMesa)
else()
  target_sources(manipcd_render PRIVATE osmesa_renderer_stub.cpp)
endif()
target_link_libraries(manipcd_render PUBLIC manipcd_collision PRIVATE PNG::PNG yaml-cpp)

add_subdirectory(plot)
