# A project outside the tree that uses only the installed package (find_package(manipcd)): the
# install test (tests/install/run_install_test.cmake) configures, builds and runs it, against the
# full package and against a library-only one (no Bullet, OMPL, renderer or tool).
cmake_minimum_required(VERSION 3.24)
project(manipcd_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(manipcd 0.2 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE manipcd::manipcd)
if(TARGET manipcd::ompl)
  target_link_libraries(consumer PRIVATE manipcd::ompl)
  target_compile_definitions(consumer PRIVATE CONSUMER_WITH_OMPL=1)
endif()
# The Bullet example of the source tree, built against the installed headers and manipcd::bullet_ext.
if(TARGET manipcd::bullet_ext AND MANIPCD_BULLET_EXAMPLE_SOURCE)
  add_executable(bullet_example ${MANIPCD_BULLET_EXAMPLE_SOURCE})
  target_link_libraries(bullet_example PRIVATE manipcd::bullet_ext)
endif()
