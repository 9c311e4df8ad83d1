# The stages of the library, bottom up: core -> geometry -> robot -> scene -> collision -> gpu
# (cuda/) -> bullet_ext (src/bullet) -> ompl (src/ompl) -> render -> sim (the tool). Each is a
# static library manipcd_<stage> (manipcd::<stage>) that links only the stages below it.
#
# In the build tree a stage sees only its own headers and, through what it links, those of the
# stages below: its public headers come from a directory of links of its own,
# build/layers/include/<stage>/manipcd/<stage> -> include/manipcd/<stage>, and its private ones
# from build/layers/src/<stage>/<folder> -> src/<folder>. So a core file that includes
# "manipcd/gpu/..." or a collision file that includes "bullet/convert.h" does not compile.
# scripts/check-layers.sh checks the same rules on the include lines (system headers included).
include(GNUInstallDirs)
set(MANIPCD_LAYER_DIR ${PROJECT_BINARY_DIR}/layers)

# A symbolic link `link` -> `original`, replaced when it exists.
function(manipcd_layer_link original link)
  get_filename_component(parent ${link} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  if(IS_SYMLINK ${link} OR EXISTS ${link})
    file(REMOVE ${link})
  endif()
  file(CREATE_LINK ${original} ${link} SYMBOLIC)
endfunction()

# manipcd_add_stage(<stage> [HEADERS <dir of include/manipcd/>] [PRIVATE_DIR <folder>])
# The stage library manipcd_<stage> (export name <stage>), without sources yet. HEADERS: its
# public headers (#include "manipcd/<dir>/..."); PRIVATE_DIR: the source folder whose headers it
# includes as "<folder name>/..." (private, not installed).
function(manipcd_add_stage stage)
  cmake_parse_arguments(ARG "" "HEADERS;PRIVATE_DIR" "" ${ARGN})
  set(target manipcd_${stage})
  add_library(${target} STATIC)
  add_library(manipcd::${stage} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${stage})
  if(ARG_HEADERS)
    manipcd_layer_link(${PROJECT_SOURCE_DIR}/include/manipcd/${ARG_HEADERS}
                       ${MANIPCD_LAYER_DIR}/include/${stage}/manipcd/${ARG_HEADERS})
    target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${MANIPCD_LAYER_DIR}/include/${stage}>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  endif()
  if(ARG_PRIVATE_DIR)
    manipcd_stage_private_headers(${stage} ${ARG_PRIVATE_DIR})
    target_include_directories(${target} PRIVATE ${MANIPCD_LAYER_DIR}/src/${stage})
  endif()
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:manipcd_warnings>)
endfunction()

# The private-header directory of a stage (build/layers/src/<stage>, holding <folder name> ->
# <folder>), for the stage itself and, through manipcd_<stage>_internal (an INTERFACE target of
# the build tree only), for the stages above it that use its internals (gpu and bullet_ext use
# collision's kernels) and for the tests.
function(manipcd_stage_private_headers stage folder)
  get_filename_component(name ${folder} NAME)
  manipcd_layer_link(${PROJECT_SOURCE_DIR}/${folder} ${MANIPCD_LAYER_DIR}/src/${stage}/${name})
  if(NOT TARGET manipcd_${stage}_internal)
    add_library(manipcd_${stage}_internal INTERFACE)
    target_include_directories(manipcd_${stage}_internal INTERFACE ${MANIPCD_LAYER_DIR}/src/${stage})
  endif()
endfunction()
