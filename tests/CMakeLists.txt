find_package(GTest REQUIRED)
include(GoogleTest)

# Random generators, fixtures and the CLI runner shared by every test (as coal's test/utility).
add_library(manipcd_test_util STATIC util/cli.cpp util/random_geometry.cpp util/results.cpp
            util/scenario.cpp)
target_include_directories(manipcd_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(manipcd_test_util PUBLIC manipcd manipcd_sim GTest::gtest)
target_compile_definitions(manipcd_test_util PUBLIC
  MANIPCD_TEST_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  MANIPCD_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# manipcd_add_test(<name> <sources...>): one gtest executable, each TEST registered with CTest
# (skips reported as skipped).
function(manipcd_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE manipcd_test_util manipcd_warnings GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(robot)
add_subdirectory(scene)
add_subdirectory(collision)
add_subdirectory(sim)
add_subdirectory(bullet)
add_subdirectory(render)
add_subdirectory(gpu)
add_subdirectory(ompl)
add_subdirectory(install)
if(MANIPCD_HAVE_PYTHON)
  add_subdirectory(python)
endif()

# The layer rules on the include lines (scripts/check-layers.py): what the per-stage targets
# cannot stop, such as a system header in the wrong stage.
find_program(MANIPCD_PYTHON3 NAMES python3)
if(MANIPCD_PYTHON3)
  add_test(NAME Layers.IncludesFollowTheLayerRules
           COMMAND ${MANIPCD_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check-layers.py ${PROJECT_SOURCE_DIR})
endif()
