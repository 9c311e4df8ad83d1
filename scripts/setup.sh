#!/usr/bin/env bash
# Quick start, step 1: install what is missing, build (Release) and run the main job on the
# built-in default scene. Extra arguments go to the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build --target manipcd_cli -j"$(nproc)"
exec build/sim/manipcd run "$@"
