# Off-screen rendering of replays and the reports' plots, the render stage (manipcd_render): the
# abstract scene (scene_view), the one image type with its PNG codec (image), the one text entry
# point (text: FreeType, the bitmap font as its fallback), line plots (line_plot: bench's and
# validate's figures) and the one GL backend (OSMesa). Built without OSMesa the backend says it
# is unavailable; built without FreeType text is drawn in the bitmap font. It draws what it is
# handed: it links collision (the Checker's results it colours) and nothing above. Headers are
# included as "render/..." (build tree only, not installed).
manipcd_add_stage(render)
manipcd_stage_private_headers(render render)
target_include_directories(manipcd_render PUBLIC ${MANIPCD_LAYER_DIR}/src/render)
target_sources(manipcd_render PRIVATE scene_view.cpp image.cpp text.cpp bitmap_font.cpp
                                      line_plot.cpp)
if(MANIPCD_HAVE_OSMESA)
  target_sources(manipcd_render PRIVATE osmesa_renderer.cpp)
  target_link_libraries(manipcd_render PRIVATE PkgConfig::OSMesa)
else()
  target_sources(manipcd_render PRIVATE osmesa_renderer_stub.cpp)
endif()
target_link_libraries(manipcd_render PUBLIC manipcd_collision PRIVATE PNG::PNG)

# Text through FreeType (Debian: libfreetype-dev) in a TrueType font (fonts-dejavu-core), both
# optional: without the library, or where the font file is missing at run time, text falls back
# to the bitmap font. Looked for here, so that a build without the renderer never needs it.
set(MANIPCD_WITH_FREETYPE AUTO CACHE STRING
    "Anti-aliased text through FreeType in render/: AUTO (when found), ON, OFF")
set_property(CACHE MANIPCD_WITH_FREETYPE PROPERTY STRINGS AUTO ON OFF)
set(MANIPCD_FONT "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf" CACHE FILEPATH
    "TrueType font of the renderer's text (overridden at run time by $MANIPCD_FONT)")
set(MANIPCD_HAVE_FREETYPE OFF)
if(MANIPCD_WITH_FREETYPE STREQUAL "OFF")
  message(STATUS "FreeType off (MANIPCD_WITH_FREETYPE=OFF): text in the built-in bitmap font")
else()
  find_package(Freetype QUIET)
  if(FREETYPE_FOUND)
    set(MANIPCD_HAVE_FREETYPE ON)
    message(STATUS "FreeType ${FREETYPE_VERSION_STRING}: text in ${MANIPCD_FONT}")
  elseif(MANIPCD_WITH_FREETYPE STREQUAL "ON")
    message(FATAL_ERROR "MANIPCD_WITH_FREETYPE=ON but FreeType is not found "
                        "(Debian: apt install libfreetype-dev)")
  else()
    message(STATUS "FreeType not found: text in the built-in bitmap font")
  endif()
endif()
if(MANIPCD_HAVE_FREETYPE)
  target_sources(manipcd_render PRIVATE freetype_face.cpp)
  target_link_libraries(manipcd_render PRIVATE Freetype::Freetype)
else()
  target_sources(manipcd_render PRIVATE freetype_face_stub.cpp)
endif()
set_property(SOURCE text.cpp APPEND PROPERTY COMPILE_DEFINITIONS "MANIPCD_FONT=\"${MANIPCD_FONT}\"")
