#!/usr/bin/env bash
# The library alone (issue 14): configure, build and install manipcd with the tool, Bullet, OMPL
# and the renderer off, so that only Eigen, urdfdom, assimp, yaml-cpp and Qhull (and CUDA when
# nvcc is found) are needed; then move the installed prefix and build and run
# tests/install/consumer against it (tests/install/run_install_test.cmake, LIBRARY_ONLY=ON).
# Fails when the configure finds a package a library-only build must not look for.
# Extra arguments go to the configure (e.g. -DMANIPCD_WITH_CUDA=OFF). Build dir: build-lib/.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-lib
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMANIPCD_BUILD_TESTS=OFF \
  -DMANIPCD_BUILD_CLI=OFF -DMANIPCD_WITH_OMPL=OFF -DMANIPCD_WITH_RENDER=OFF -DMANIPCD_WITH_BULLET=OFF \
  "$@"
# None of the optional packages may have been looked for (their find_* results land in the cache).
if cmake -LA -N "$build" | grep -Ei '^(Bullet|ompl|CLI11|PNG|OSMesa|nlohmann_json|fcl|pybind11|MANIPCD_OMPL_LIBRARY|MANIPCD_Bullet)[A-Za-z0-9_-]*(_DIR|_LIBRARY|_INCLUDE_DIR|_PATH)?:' ; then
  echo "test-library-only: the library-only configure looked for an optional package (above)" >&2
  exit 1
fi
cmake --build "$build" -j"$(nproc)"
exec cmake -DBUILD_DIR="$PWD/$build" -DWORK_DIR="$PWD/$build/install-test" \
  -DCONSUMER_DIR="$PWD/tests/install/consumer" -DCXX_COMPILER="$(cmake -LA -N "$build" | sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p')" \
  -DGENERATOR=Ninja -DLIBRARY_ONLY=ON -P tests/install/run_install_test.cmake
