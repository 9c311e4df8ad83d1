cmake_minimum_required(VERSION 3.24)
project(manipcd VERSION 0.2.0 DESCRIPTION "Collision detection for robotic manipulators on Bullet"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(MANIPCD_WITH_CUDA AUTO CACHE STRING "Build the CUDA backend: AUTO (when nvcc is found), ON, OFF")
set_property(CACHE MANIPCD_WITH_CUDA PROPERTY STRINGS AUTO ON OFF)
option(MANIPCD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MANIPCD_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
# The stages above the library's core (geometry .. gpu): each can be left out, and with all four
# OFF the library needs only Eigen, urdfdom, assimp, yaml-cpp and Qhull (plus CUDA when found).
option(MANIPCD_WITH_BULLET "Build the Bullet extension manipcd::bullet_ext (src/bullet)" ON)
option(MANIPCD_WITH_OMPL "Build the OMPL planning adapters manipcd::ompl (src/ompl)" ON)
option(MANIPCD_WITH_RENDER "Build the off-screen renderer and plots (render/)" ON)
option(MANIPCD_BUILD_CLI "Build the manipcd tool (sim/; needs Bullet, OMPL and the renderer)" ON)
if(MANIPCD_BUILD_CLI AND NOT (MANIPCD_WITH_BULLET AND MANIPCD_WITH_OMPL AND MANIPCD_WITH_RENDER))
  message(FATAL_ERROR "MANIPCD_BUILD_CLI needs MANIPCD_WITH_BULLET, MANIPCD_WITH_OMPL and "
                      "MANIPCD_WITH_RENDER (or set MANIPCD_BUILD_CLI=OFF for the library alone)")
endif()
if(MANIPCD_BUILD_TESTS AND NOT MANIPCD_BUILD_CLI)
  message(STATUS "manipcd: tests off (they need the tool: MANIPCD_BUILD_CLI=ON)")
  set(MANIPCD_BUILD_TESTS OFF)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ManipcdDependencies)
include(ManipcdCuda)
include(ManipcdSanitizers)
include(ManipcdPython)

# Every target of ours gets the same warnings.
add_library(manipcd_warnings INTERFACE)
target_compile_options(manipcd_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter>
  $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<BOOL:${MANIPCD_WARNINGS_AS_ERRORS}>>:-Werror>)

# One static library per stage (cmake/ManipcdStages.cmake), each linking only the stages below
# it; manipcd (manipcd::manipcd) is the umbrella of the core stages, core .. gpu.
include(ManipcdStages)
add_subdirectory(src)   # core, geometry, robot, scene, collision; bullet_ext and ompl after gpu
if(MANIPCD_WITH_RENDER)
  add_subdirectory(render)
endif()
if(MANIPCD_BUILD_CLI)
  add_subdirectory(sim)
endif()
if(MANIPCD_HAVE_PYTHON AND MANIPCD_BUILD_CLI)
  add_subdirectory(python)
endif()

if(MANIPCD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MANIPCD_BUILD_FUZZERS AND MANIPCD_BUILD_CLI)
  add_subdirectory(fuzz)
endif()

include(ManipcdInstall)
