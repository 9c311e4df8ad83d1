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

add_library(manipcd)
add_library(manipcd::manipcd ALIAS manipcd)
target_include_directories(manipcd PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(manipcd
  PUBLIC Eigen3::Eigen
  PRIVATE manipcd_warnings urdfdom::urdfdom_model Qhull::qhull_r yaml-cpp
          nlohmann_json::nlohmann_json)
add_subdirectory(src)
add_subdirectory(cuda)
add_subdirectory(render)
add_subdirectory(sim)
if(MANIPCD_HAVE_PYTHON)
  add_subdirectory(python)
endif()

if(MANIPCD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MANIPCD_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

include(ManipcdInstall)
