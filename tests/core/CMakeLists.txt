manipcd_add_test(test_core test_parallel.cpp)
