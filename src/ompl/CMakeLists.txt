# OMPL adapters and the planning entry point (`manipcd plan`): the ompl stage (manipcd::ompl), so
# that only what plans links OMPL (and its Boost and ODE dependencies). It needs the collision
# stage only (Checker, swept check).
manipcd_add_stage(ompl HEADERS ompl)
target_sources(manipcd_ompl PRIVATE adapters.cpp plan.cpp)
target_link_libraries(manipcd_ompl PUBLIC manipcd_collision manipcd::ompl_thirdparty)
