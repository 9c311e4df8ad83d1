# Off-screen rendering of replays: the abstract scene (scene_view), images (PNG, bitmap text,
# grids) and the one GL backend (OSMesa). Built without OSMesa the backend says it is unavailable.
# plot/ (line plots for reports) is a separate library.
add_library(manipcd_render STATIC scene_view.cpp image.cpp bitmap_font.cpp)
if(MANIPCD_HAVE_OSMESA)
  target_sources(manipcd_render PRIVATE osmesa_renderer.cpp)
  target_link_libraries(manipcd_render PRIVATE PkgConfig::OSMesa)
else()
  target_sources(manipcd_render PRIVATE osmesa_renderer_stub.cpp)
endif()
target_include_directories(manipcd_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(manipcd_render PUBLIC manipcd PRIVATE manipcd_warnings PNG::PNG yaml-cpp)

add_subdirectory(plot)
