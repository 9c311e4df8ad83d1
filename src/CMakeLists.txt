# The library's stages, bottom up (cmake/ManipcdStages.cmake); each folder defines its target.
manipcd_add_stage(core HEADERS core)
target_sources(manipcd_core PRIVATE core/error.cpp core/parallel.cpp core/atomic_file.cpp)
find_package(Threads REQUIRED)
target_link_libraries(manipcd_core PUBLIC Threads::Threads)
target_link_libraries(manipcd_core PUBLIC Eigen3::Eigen)
add_subdirectory(geometry)
add_subdirectory(robot)
add_subdirectory(scene)
add_subdirectory(collision)
add_subdirectory(${PROJECT_SOURCE_DIR}/cuda ${PROJECT_BINARY_DIR}/cuda)

# The umbrella: the core stages (core .. gpu), what `manipcd::manipcd` always meant.
add_library(manipcd INTERFACE)
add_library(manipcd::manipcd ALIAS manipcd)
target_link_libraries(manipcd INTERFACE manipcd_core manipcd_geometry manipcd_robot manipcd_scene
                      manipcd_collision manipcd_gpu)

if(MANIPCD_WITH_BULLET)
  add_subdirectory(bullet)
endif()
if(MANIPCD_WITH_OMPL)
  add_subdirectory(ompl)
endif()
