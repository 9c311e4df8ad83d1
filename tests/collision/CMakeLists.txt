manipcd_add_test(test_collision test_checker.cpp)
manipcd_add_test(test_fast_path test_fast_path.cpp)
# The fast path's private stages (index, flattened chain) are tested directly.
target_include_directories(test_fast_path PRIVATE ${PROJECT_SOURCE_DIR}/src)
manipcd_add_test(test_swept test_swept.cpp)
