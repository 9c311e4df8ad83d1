#!/usr/bin/env bash
# The test suite under sanitizers (clang). Two jobs:
#   asan  build-asan: AddressSanitizer + UndefinedBehaviorSanitizer, the whole ctest suite (the
#         tests that run the tool run the sanitized tool). Any report fails the test.
#   tsan  build-tsan: ThreadSanitizer, the checker's thread-safety tests only (the const query
#         path run from several threads). TSan needs every library that touches shared memory to
#         be instrumented; ours are, Debian's (yaml-cpp, urdfdom, assimp, Qhull) are not, but the
#         threads under test call only our code (loading happens before the threads start), so
#         no suppressions are needed.
#   scripts/test-sanitizers.sh            # both
#   scripts/test-sanitizers.sh asan -R Cli   # one job; extra arguments go to ctest (asan only)
# Build directories: ASAN_BUILD_DIR (default build-asan), TSAN_BUILD_DIR (default build-tsan).
# The Python module and its pytest suite are left out of both builds (MANIPCD_PYTHON=OFF): an
# instrumented extension cannot be loaded into the uninstrumented /usr/bin/python3 without
# preloading the sanitizer runtime into the interpreter; scripts/test.sh runs them.
# Third-party code is not instrumented; LeakSanitizer ignores assimp's own leaks on malformed
# files (fuzz/lsan.supp).
set -euo pipefail
cd "$(dirname "$0")/.."
job=${1:-all}
[ $# -gt 0 ] && shift
jobs=$(nproc)

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:strict_string_checks=1
export LSAN_OPTIONS=suppressions=$PWD/fuzz/lsan.supp
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1

configure() {  # <dir> <sanitizers>
  CC=${CC:-clang} CXX=${CXX:-clang++} cmake -S . -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DMANIPCD_WITH_CUDA=OFF -DMANIPCD_BUILD_TESTS=ON -DMANIPCD_PYTHON=OFF -DMANIPCD_SANITIZE="$2" >/dev/null
}

if [ "$job" = asan ] || [ "$job" = all ]; then
  dir=${ASAN_BUILD_DIR:-build-asan}
  configure "$dir" address,undefined
  cmake --build "$dir" -j"$jobs"
  (cd "$dir" && ctest --output-on-failure -j"$jobs" "$@")
  echo "test-sanitizers: asan+ubsan suite passed ($dir)"
fi

if [ "$job" = tsan ] || [ "$job" = all ]; then
  dir=${TSAN_BUILD_DIR:-build-tsan}
  configure "$dir" thread
  cmake --build "$dir" --target test_collision -j"$jobs"
  "$dir/tests/collision/test_collision" --gtest_filter='*ThreadSafe*'
  echo "test-sanitizers: tsan thread-safety tests passed ($dir)"
fi
