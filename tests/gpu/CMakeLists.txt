# GPU backend tests. Device tests skip (with the reason) where no usable GPU exists; the chain-math
# tests run the device's math on the CPU and need only the CUDA build.
manipcd_add_test(test_gpu test_gpu.cpp)
if(MANIPCD_HAVE_CUDA)
  target_include_directories(test_gpu PRIVATE ${PROJECT_SOURCE_DIR}/cuda ${PROJECT_SOURCE_DIR}/src)
endif()
# Only the shared libraries the tests really call (they are carried to the GPU machine).
target_link_options(test_gpu PRIVATE -Wl,--as-needed)

# Contact and certified paths (exact equality with the CPU) and the candidate completion, which
# runs on the CPU too.
manipcd_add_test(test_gpu_contacts test_gpu_contacts.cpp)
# cuda/: the classification's float math and the contact path's host side, run on the CPU too.
target_include_directories(test_gpu_contacts PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/cuda)
target_link_options(test_gpu_contacts PRIVATE -Wl,--as-needed)

# Batched distances (issue 8) against the CPU DistanceQuery; device tests skip without a GPU.
manipcd_add_test(test_gpu_distance test_gpu_distance.cpp)
target_link_options(test_gpu_distance PRIVATE -Wl,--as-needed)

# Exact mode on the device (issue 12): verdicts and first pairs equal the CPU's Checker in exact
# mode on every configuration; the device's decision also runs on the CPU (no GPU needed).
manipcd_add_test(test_gpu_exact test_gpu_exact.cpp)
if(MANIPCD_HAVE_CUDA)
  target_include_directories(test_gpu_exact PRIVATE ${PROJECT_SOURCE_DIR}/cuda ${PROJECT_SOURCE_DIR}/src)
endif()
target_link_options(test_gpu_exact PRIVATE -Wl,--as-needed)

# GpuChecker::updatePointCloud (issue 15) against a fresh CPU Checker; device tests skip without
# a GPU, the fallback test runs everywhere.
manipcd_add_test(test_gpu_cloud test_gpu_cloud.cpp)
target_link_options(test_gpu_cloud PRIVATE -Wl,--as-needed)
