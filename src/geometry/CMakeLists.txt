target_sources(manipcd PRIVATE obb.cpp polyhedron.cpp lp_intersection.cpp)
