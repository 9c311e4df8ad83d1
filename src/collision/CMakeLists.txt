# The Checker facade, its kernels, the narrow phase, distances and the swept check.
manipcd_add_stage(collision HEADERS collision PRIVATE_DIR src/collision)
# The point index builds cloud grids with scene/point_cloud.h (the scene stage's internals), and
# its header is among the internals gpu and bullet_ext use.
target_link_libraries(manipcd_collision PUBLIC manipcd_scene PRIVATE $<BUILD_INTERFACE:manipcd_scene_internal>)
target_link_libraries(manipcd_collision_internal INTERFACE manipcd_scene_internal)
target_sources(manipcd_collision PRIVATE checker.cpp link_box_chain.cpp point_index.cpp points_in_box_cpu.cpp
                               distance.cpp swept.cpp narrow_phase/narrow_phase.cpp
                               narrow_phase/obstacle_shape.cpp batch_lanes.cpp batch_lanes_sse2.cpp)
# The batch path's kernels, one translation unit per ISA (batch_lanes.h says why). No FMA
# contraction in any of them: each lane must round like the scalar code.
set_source_files_properties(batch_lanes_sse2.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-Wno-psabi")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(manipcd_collision PRIVATE batch_lanes_avx2.cpp batch_lanes_avx512.cpp)
  set_source_files_properties(batch_lanes_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off;-Wno-psabi")
  set_source_files_properties(batch_lanes_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mavx512bw;-mfma;-ffp-contract=off;-Wno-psabi")
  set_source_files_properties(batch_lanes.cpp PROPERTIES COMPILE_DEFINITIONS MANIPCD_LANES_X86)
endif()
# -fopenmp-simd honours `#pragma omp simd` without linking an OpenMP runtime. No FMA contraction:
# the AVX2 clone must evaluate the point predicate bit for bit like the scalar code elsewhere, so
# that every path (naive, indexed, contacts) agrees on samples that lie on a box face. The narrow
# phase evaluates the same predicate (and the SAT, whose error argument assumes plain rounding).
set_source_files_properties(points_in_box_cpu.cpp point_index.cpp narrow_phase/narrow_phase.cpp
                            narrow_phase/obstacle_shape.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd;-ffp-contract=off")
set_source_files_properties(link_box_chain.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd")
# Distance queries: inside tests and slacks must round like the checker's (distance <= 0 exactly
# where the points path reports a sample).
set_source_files_properties(distance.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
