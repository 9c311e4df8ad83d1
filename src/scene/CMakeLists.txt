target_sources(manipcd PRIVATE polygon_mesh.cpp sampling.cpp scene_loader.cpp mesh_loader.cpp)
