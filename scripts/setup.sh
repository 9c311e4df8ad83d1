#!/usr/bin/env bash
# Quick start, step 1: install what is missing, build (Release) the tool and the Python module
# (build/python: PYTHONPATH=build/python python3 -c "import manipcd") and run the main job on
# the built-in default scene. Extra arguments go to the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMANIPCD_PYTHON=ON
cmake --build build --target manipcd_cli manipcd_python -j"$(nproc)"
exec build/sim/manipcd run "$@"
