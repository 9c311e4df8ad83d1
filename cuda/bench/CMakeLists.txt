# The GPU benchmark: ceilings (FFMA issue rate, point-test roofline, copy bandwidth), the kernels
# on scenes, end-to-end latencies, contacts/certified paths, the batched Bullet dispatcher and
# the paper's 100-iteration loop against the CPU checker. One library, two front ends:
# manipcd_gpu_bench (few libraries: carried to the device machine) and `manipcd bench --gpu`.
add_library(manipcd_gpu_bench_lib STATIC manipcd_gpu_bench.cpp ceiling_kernels.cu)
target_include_directories(manipcd_gpu_bench_lib PRIVATE ${PROJECT_SOURCE_DIR}/cuda
                           PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(manipcd_gpu_bench_lib PUBLIC manipcd manipcd_bullet_ext
                      PRIVATE manipcd_collision_internal manipcd_warnings CUDA::cudart_static CLI11::CLI11)
target_compile_definitions(manipcd_gpu_bench_lib PRIVATE MANIPCD_BENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
target_compile_options(manipcd_gpu_bench_lib PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-lineinfo>)
set_property(TARGET manipcd_gpu_bench_lib PROPERTY CUDA_STANDARD 17)

add_executable(manipcd_gpu_bench gpu_bench_main.cpp)
target_link_libraries(manipcd_gpu_bench PRIVATE manipcd_gpu_bench_lib manipcd_warnings)
# Only the shared libraries the benchmark really calls (the device machine gets them carried).
target_link_options(manipcd_gpu_bench PRIVATE -Wl,--as-needed)
