# One library; each stage folder adds its own sources.
target_sources(manipcd PRIVATE core/error.cpp)
add_subdirectory(geometry)
add_subdirectory(robot)
add_subdirectory(scene)
add_subdirectory(collision)
add_subdirectory(bullet)
add_subdirectory(ompl)
