# The command-line tool and the replay/scenario code around it: the top stage, over all others.
# Its headers are included as "sim/..." (build/layers/src/sim, cmake/ManipcdStages.cmake).
manipcd_stage_private_headers(sim sim)
add_library(manipcd_sim STATIC scenario.cpp camera_file.cpp replay.cpp dynamics.cpp run.cpp
            result_json.cpp)
target_include_directories(manipcd_sim PUBLIC ${MANIPCD_LAYER_DIR}/src/sim)
target_link_libraries(manipcd_sim PUBLIC manipcd manipcd_render manipcd_bullet_ext
                      PRIVATE manipcd_warnings nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(manipcd_sim PRIVATE
  MANIPCD_SOURCE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  MANIPCD_INSTALL_ASSETS_DIR="${CMAKE_INSTALL_PREFIX}/share/manipcd/assets")

add_executable(manipcd_cli main.cpp cmd_check.cpp cmd_info.cpp cmd_run.cpp)
set_target_properties(manipcd_cli PROPERTIES OUTPUT_NAME manipcd)
target_link_libraries(manipcd_cli PRIVATE manipcd_sim manipcd_warnings CLI11::CLI11
                      nlohmann_json::nlohmann_json Threads::Threads)

# Validation against Bullet's GJK (manipcd validate); apart from manipcd_sim so that only what
# needs Bullet links it.
# FCL 0.7 (optional): the bench's baseline and validate's mesh reference; a stub without it.
if(MANIPCD_HAVE_FCL)
  add_library(manipcd_fcl_baseline STATIC bench_baselines.cpp bench_fcl.cpp)
  target_link_libraries(manipcd_fcl_baseline PRIVATE fcl)
else()
  add_library(manipcd_fcl_baseline STATIC bench_baselines.cpp bench_fcl_stub.cpp)
endif()
target_include_directories(manipcd_fcl_baseline PUBLIC ${MANIPCD_LAYER_DIR}/src/sim)
target_link_libraries(manipcd_fcl_baseline PUBLIC manipcd PRIVATE manipcd_warnings)
# Brute-force exact referees (box against triangles, containment): validate and the tests.
add_library(manipcd_referee STATIC referee.cpp)
target_include_directories(manipcd_referee PUBLIC ${MANIPCD_LAYER_DIR}/src/sim)
target_link_libraries(manipcd_referee PUBLIC manipcd PRIVATE manipcd_warnings)
add_library(manipcd_validation STATIC validation.cpp)
target_include_directories(manipcd_validation PUBLIC ${MANIPCD_LAYER_DIR}/src/sim)
target_link_libraries(manipcd_validation PUBLIC manipcd_bullet_ext manipcd_referee
                      PRIVATE manipcd_fcl_baseline manipcd_warnings Threads::Threads)
target_sources(manipcd_cli PRIVATE cmd_validate.cpp)
target_link_libraries(manipcd_cli PRIVATE manipcd_validation)
# manipcd bench: our methods beside Bullet's pipeline and (optional) FCL 0.7.
target_sources(manipcd_cli PRIVATE cmd_bench.cpp bench_bullet.cpp)
if(TARGET manipcd_gpu_bench_lib)  # manipcd bench --gpu
  target_link_libraries(manipcd_cli PRIVATE manipcd_gpu_bench_lib)
  target_compile_definitions(manipcd_cli PRIVATE MANIPCD_HAVE_GPU_BENCH=1)
endif()
target_link_libraries(manipcd_cli PRIVATE manipcd_bullet)
target_link_libraries(manipcd_cli PRIVATE manipcd_fcl_baseline)
# manipcd plan: OMPL RRTConnect through the adapters in src/ompl.
target_sources(manipcd_cli PRIVATE cmd_plan.cpp)
target_link_libraries(manipcd_cli PRIVATE manipcd_ompl)
add_subdirectory(examples)
install(TARGETS manipcd_cli RUNTIME DESTINATION bin)
