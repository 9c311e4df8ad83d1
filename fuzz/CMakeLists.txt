# libFuzzer targets, one per loader (MANIPCD_BUILD_FUZZERS=ON, clang). Everything of ours is
# built with fuzzer coverage plus ASan/UBSan (cmake/ManipcdSanitizers.cmake); the targets add
# libFuzzer's main. Seeds: fuzz/corpus/<target>/. Run: scripts/run-fuzzers.sh.
set(MANIPCD_FUZZ_TARGETS fuzz_urdf fuzz_srdf fuzz_scene fuzz_trajectory fuzz_mesh)
foreach(target ${MANIPCD_FUZZ_TARGETS})
  add_executable(${target} ${target}.cpp)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE manipcd manipcd_sim manipcd_warnings)
  target_compile_definitions(${target} PRIVATE
    MANIPCD_FUZZ_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    MANIPCD_FUZZ_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(manipcd_fuzzers DEPENDS ${MANIPCD_FUZZ_TARGETS})
