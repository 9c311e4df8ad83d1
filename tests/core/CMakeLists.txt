manipcd_add_test(test_core test_parallel.cpp test_atomic_file.cpp)
