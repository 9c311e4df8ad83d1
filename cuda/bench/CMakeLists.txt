# manipcd_gpu_bench: ceilings (FFMA issue rate, point-test roofline, copy bandwidth), the kernel
# on scenes, end-to-end latencies and the paper's 100-iteration loop against the CPU checker.
add_executable(manipcd_gpu_bench manipcd_gpu_bench.cpp ceiling_kernels.cu)
target_include_directories(manipcd_gpu_bench PRIVATE ${PROJECT_SOURCE_DIR}/cuda ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(manipcd_gpu_bench PRIVATE manipcd manipcd_bullet_ext manipcd_warnings CUDA::cudart_static)
target_compile_definitions(manipcd_gpu_bench PRIVATE MANIPCD_BENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
target_compile_options(manipcd_gpu_bench PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-lineinfo>)
set_property(TARGET manipcd_gpu_bench PROPERTY CUDA_STANDARD 17)
# Only the shared libraries the benchmark really calls (the device machine gets them carried).
target_link_options(manipcd_gpu_bench PRIVATE -Wl,--as-needed)
