# OMPL adapters and the planning entry point (`manipcd plan`): a library of its own, so that only
# what plans links OMPL (and its Boost and ODE dependencies).
add_library(manipcd_ompl STATIC adapters.cpp plan.cpp)
add_library(manipcd::ompl ALIAS manipcd_ompl)
target_link_libraries(manipcd_ompl PUBLIC manipcd manipcd_ompl_thirdparty PRIVATE manipcd_warnings)
