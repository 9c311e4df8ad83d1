manipcd_add_test(test_scene test_sampling.cpp test_scene_loader.cpp test_point_cloud_files.cpp)
# The mesh reader helper and its client (issue 16); the private protocol is tested directly.
manipcd_add_test(test_mesh_reader test_mesh_reader.cpp)
target_include_directories(test_mesh_reader PRIVATE ${PROJECT_SOURCE_DIR}/src)
# Not a test: the helper's overhead against assimp in-process (docs/reliability.md).
add_executable(bench_mesh_reader bench_mesh_reader.cpp)
target_link_libraries(bench_mesh_reader PRIVATE manipcd manipcd_assimp_reader manipcd_warnings)
