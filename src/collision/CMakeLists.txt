target_sources(manipcd PRIVATE checker.cpp points_in_box_cpu.cpp)
# -fopenmp-simd honours `#pragma omp simd` without linking an OpenMP runtime.
set_source_files_properties(points_in_box_cpu.cpp TARGET_DIRECTORY manipcd
                            PROPERTIES COMPILE_OPTIONS "-fopenmp-simd")
