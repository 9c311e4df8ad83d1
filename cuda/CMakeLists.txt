# GPU backend (issue 4). Kernels live here; public headers stay CUDA-free.
# With CUDA the backend's sources join the manipcd library; without it a stub keeps the same API
# and reports the GPU as unavailable.
if(MANIPCD_HAVE_CUDA)
  target_sources(manipcd PRIVATE
    gpu_checker.cpp
    device_model.cpp
    check_kernels.cu
    gpu_distance.cpp
    distance_kernels.cu
    point_set_query.cpp
    pair_kernels.cu
    exact_model.cpp
    exact_kernels.cu)
  target_include_directories(manipcd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Static runtime: the library needs only the driver on the target machine.
  target_link_libraries(manipcd PRIVATE CUDA::cudart_static)
  # -lineinfo lets compute-sanitizer and ncu name source lines; it does not change the code.
  target_compile_options(manipcd PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-lineinfo>)
  target_compile_definitions(manipcd PUBLIC MANIPCD_HAVE_CUDA=1)
  # CMake 3.25 (Debian 12) knows no CUDA20 flags for nvcc 13 and fails at generate time; the .cu
  # files need only C++17 (the .cpp files keep C++20).
  set_property(TARGET manipcd PROPERTY CUDA_STANDARD 17)
  add_subdirectory(bench)
else()
  target_sources(manipcd PRIVATE gpu_checker_stub.cpp point_set_query.cpp gpu_distance_stub.cpp)
endif()
