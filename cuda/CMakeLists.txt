# GPU backend (issue 4): the gpu stage, manipcd_gpu (manipcd::gpu), on top of collision. Kernels
# live here; public headers (include/manipcd/gpu/) stay CUDA-free. With CUDA the backend's
# sources make the library; without it a stub keeps the same API and reports the GPU as
# unavailable. It uses collision's private kernels (point test, SAT, candidate check) through
# manipcd_collision_internal; cuda/ parses no files.
manipcd_add_stage(gpu HEADERS gpu)
target_link_libraries(manipcd_gpu PUBLIC manipcd_collision PRIVATE $<BUILD_INTERFACE:manipcd_collision_internal>)
target_sources(manipcd_gpu PRIVATE batch_args.cpp gpu_swept.cpp point_set_query.cpp)
if(MANIPCD_HAVE_CUDA)
  target_sources(manipcd_gpu PRIVATE
    gpu_checker.cpp
    device_model.cpp
    check_kernels.cu
    gpu_distance.cpp
    distance_kernels.cu
    contact_kernels.cu
    exact_model.cpp
    exact_kernels.cu)
  target_include_directories(manipcd_gpu PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Static runtime: the library needs only the driver on the target machine.
  target_link_libraries(manipcd_gpu PRIVATE CUDA::cudart_static)
  # -lineinfo lets compute-sanitizer and ncu name source lines; it does not change the code.
  target_compile_options(manipcd_gpu PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-lineinfo>)
  target_compile_definitions(manipcd_gpu PUBLIC MANIPCD_HAVE_CUDA=1)
  # CMake 3.25 (Debian 12) knows no CUDA20 flags for nvcc 13 and fails at generate time; the .cu
  # files need only C++17 (the .cpp files keep C++20).
  set_property(TARGET manipcd_gpu PROPERTY CUDA_STANDARD 17)
  # The benchmark is a tool above the stages (it times the Bullet dispatcher too, and takes its
  # arguments with CLI11, which only the tools' builds look for).
  if(MANIPCD_WITH_BULLET AND MANIPCD_BUILD_CLI)
    add_subdirectory(bench)
  endif()
else()
  target_sources(manipcd_gpu PRIVATE gpu_checker_stub.cpp gpu_distance_stub.cpp)
  target_include_directories(manipcd_gpu PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
