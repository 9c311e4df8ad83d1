# Scenes (YAML via yaml-cpp), surface sampling, point clouds (files read by geometry's mesh reader
# helper), and scenarios (scene + its robot + self pairs + trajectory in one call: scenario.cpp,
# which is why the stage links robot).
manipcd_add_stage(scene HEADERS scene PRIVATE_DIR src/scene)
target_sources(manipcd_scene PRIVATE sampling.cpp scene_loader.cpp scenario.cpp point_cloud.cpp)
target_link_libraries(manipcd_scene PUBLIC manipcd_robot
                      PRIVATE yaml-cpp $<BUILD_INTERFACE:manipcd_geometry_internal>)
