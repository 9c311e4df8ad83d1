# libFuzzer targets, one per loader (MANIPCD_BUILD_FUZZERS=ON, clang). Everything of ours is
# built with fuzzer coverage plus ASan/UBSan (cmake/ManipcdSanitizers.cmake); the targets add
# libFuzzer's main. Seeds: fuzz/corpus/<target>/. Run: scripts/run-fuzzers.sh.
set(MANIPCD_FUZZ_TARGETS fuzz_urdf fuzz_srdf fuzz_scene fuzz_trajectory fuzz_mesh fuzz_cloud)
foreach(target ${MANIPCD_FUZZ_TARGETS})
  add_executable(${target} ${target}.cpp)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE manipcd manipcd_sim manipcd_warnings)
  target_compile_definitions(${target} PRIVATE
    MANIPCD_FUZZ_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    MANIPCD_FUZZ_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# The cloud reader runs in the helper in production; the fuzzer links it in-process (issue 15).
target_sources(fuzz_cloud PRIVATE ${PROJECT_SOURCE_DIR}/src/geometry/mesh_reader/cloud_reader.cpp)
target_include_directories(fuzz_cloud PRIVATE ${PROJECT_SOURCE_DIR}/src)
add_custom_target(manipcd_fuzzers DEPENDS ${MANIPCD_FUZZ_TARGETS})
