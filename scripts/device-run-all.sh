#!/usr/bin/env bash
# One full call on the device machine (docs/benchmarks.md, docs/reliability.md): the GPU benchmark
# first (the numbers an issue waits for), then the GPU tests and memcheck, while the CPU cores the
# GPU work leaves idle run the fuzzing campaign (nice 19). Carry build-devbundle-gpu (made by
# `MANIPCD_BUNDLE_DIR=build-devbundle-gpu scripts/make-device-bundle.sh build`) and build-fuzzpack
# (scripts/make-fuzz-bundle.sh). Everything comes back as $OUT/all.tgz plus the short summaries.
#   bash scripts/device-run-all.sh [bench args...]    (default: --exact-only on scenes 2, 3, 1)
# Environment: FUZZ_TARGETS (default "fuzz_scene fuzz_mesh"), FUZZ_SECONDS (default 420),
# FUZZ_FORK (workers per target, default 4), DEADLINE (seconds for the GPU part, default 530).
set -u
root=$(pwd)
final=${OUT:-$root/out}
mkdir -p "$final"
work=$(mktemp -d)
args=("$@")
[ ${#args[@]} -gt 0 ] || args=(--exact-only --scene scene2 --scene scene3 --scene scene1)
start=$SECONDS

pids=()
if [ -f build-fuzzpack/fuzzbundle.tar.xz ]; then
  tar xJf build-fuzzpack/fuzzbundle.tar.xz
  MANIPCD_MESH_READER=$(find "$root/build-fuzzbundle" -name manipcd-mesh-reader -type f | head -1)
  export MANIPCD_MESH_READER
  for t in ${FUZZ_TARGETS:-fuzz_scene fuzz_mesh}; do
    [ -x "build-fuzzbundle/fuzz/$t" ] || { echo "no $t in the fuzz bundle" > "$work/$t.txt"; continue; }
    (LD_LIBRARY_PATH=$root/build-fuzzbundle/lib FUZZ_BUILD_DIR=build-fuzzbundle FUZZ_NO_BUILD=1 \
       FUZZ_FORK=${FUZZ_FORK:-4} FUZZ_SECONDS=${FUZZ_SECONDS:-420} FUZZ_TIMEOUT=60 FUZZ_MERGE=1 \
       nice -n 19 scripts/run-fuzzers.sh "$t" > "$work/$t.txt" 2>&1
     echo "rc=$?" >> "$work/$t.txt") &
    pids+=($!)
  done
fi

left() { echo $(( ${DEADLINE:-530} - (SECONDS - start) )); }
# The benchmark alone first, then the tests and memcheck of the exact kernel with what is left.
OUT=$work/bench SKIP_TESTS=1 SKIP_SAN=1 T_BENCH=240 timeout "$(left)" \
  bash build-devbundle-gpu/run-gpu-checks.sh "${args[@]}" > "$work/gpu-bench.txt" 2>&1
echo "bench part rc=$? at $((SECONDS - start)) s" >> "$work/gpu-bench.txt"
OUT=$work/tests SKIP_BENCH=1 SKIP_RACE=1 SAN_TESTS=${SAN_TESTS:-test_gpu_exact} T_MEMCHECK=150 \
  timeout "$(left)" bash build-devbundle-gpu/run-gpu-checks.sh > "$work/gpu-tests.txt" 2>&1
echo "tests part rc=$? at $((SECONDS - start)) s" >> "$work/gpu-tests.txt"
for p in "${pids[@]}"; do wait "$p"; done
{ nproc; lscpu | grep -E "Model name|^Flags" | cut -c1-400; } > "$work/host.txt"
tar czf "$work/fuzz-corpus.tgz" fuzz/corpus build-fuzzbundle/fuzz-work/*.log build-fuzzbundle/fuzz-artifacts 2>/dev/null
tar czf "$final/all.tgz" -C "$work" .
cp "$work/bench/bench.md" "$final/" 2>/dev/null
cat "$work/bench/summary.txt" "$work/tests/summary.txt" > "$final/summary.txt" 2>/dev/null
tail -n 4 "$work"/fuzz_*.txt > "$final/fuzz.txt" 2>/dev/null
cat "$final/summary.txt" "$final/fuzz.txt"
cat "$work/bench/bench.md" 2>/dev/null | tail -40
