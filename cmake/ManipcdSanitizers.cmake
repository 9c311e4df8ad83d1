# MANIPCD_SANITIZE: a comma-separated list of sanitizers for every target of ours, e.g.
# "address,undefined" (scripts/test-sanitizers.sh) or "thread" (the thread-safety test).
# Third-party libraries (urdfdom, yaml-cpp, assimp, Qhull, Bullet) are Debian's uninstrumented
# builds: ASan and UBSan still check our code and every buffer we hand them; TSan does not see
# their internal accesses (see scripts/test-sanitizers.sh).
# MANIPCD_BUILD_FUZZERS: libFuzzer targets under fuzz/ (clang only); it adds fuzzer coverage
# instrumentation (-fsanitize=fuzzer-no-link) plus address,undefined to everything.
set(MANIPCD_SANITIZE "" CACHE STRING "Sanitizers for all targets: address,undefined | thread | ''")
option(MANIPCD_BUILD_FUZZERS "Build the libFuzzer targets under fuzz/ (clang only)" OFF)

set(_manipcd_sanitize "${MANIPCD_SANITIZE}")
if(MANIPCD_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MANIPCD_BUILD_FUZZERS needs clang (CMAKE_CXX_COMPILER=clang++)")
  endif()
  if(_manipcd_sanitize STREQUAL "")
    set(_manipcd_sanitize "address,undefined")
  endif()
  set(_manipcd_sanitize "fuzzer-no-link,${_manipcd_sanitize}")
endif()

if(NOT _manipcd_sanitize STREQUAL "")
  if(_manipcd_sanitize MATCHES "thread" AND _manipcd_sanitize MATCHES "address")
    message(FATAL_ERROR "MANIPCD_SANITIZE: thread cannot be combined with address")
  endif()
  # Any report is a failure: UBSan does not recover, and frames stay readable.
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-fsanitize=${_manipcd_sanitize};-fno-omit-frame-pointer;-g>")
  if(_manipcd_sanitize MATCHES "undefined")
    add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-fno-sanitize-recover=all>")
    # UBSan puts a check (null, alignment, pointer overflow) on every load, which clang's
    # vectoriser cannot keep: `#pragma omp simd` loops (src/collision/points_in_box_cpu.cpp) then
    # run scalar, with the same results, and clang says so with -Wpass-failed. Expected here, so
    # silenced in sanitizer builds only; normal clang builds still report a loop that stops
    # vectorising.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-Wno-pass-failed>")
    endif()
  endif()
  string(REPLACE "fuzzer-no-link," "" _manipcd_link_sanitize "${_manipcd_sanitize}")
  add_link_options(-fsanitize=${_manipcd_link_sanitize})
  message(STATUS "manipcd: sanitizers ${_manipcd_sanitize}")
endif()
