#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan, fuzz/) and runs each for a bounded number of
# executions, starting from the committed seeds in fuzz/corpus/<target>/ (left untouched: new
# inputs go to <build>/fuzz-work/<target>/). Any crash, sanitizer report, timeout, or exception
# other than manipcd::Error fails the script and leaves the input in <build>/fuzz-artifacts/.
#
#   scripts/run-fuzzers.sh                      # CI: default executions per target (a few minutes)
#   FUZZ_RUNS=200000 scripts/run-fuzzers.sh     # more executions for every target
#   FUZZ_SECONDS=3600 scripts/run-fuzzers.sh fuzz_scene   # one target for an hour
#   build-fuzz/fuzz/fuzz_scene build-fuzz/fuzz-artifacts/fuzz_scene/crash-...   # replay one input
#   FUZZ_SECONDS=7200 FUZZ_MERGE=1 scripts/run-fuzzers.sh fuzz_mesh   # a campaign (docs/reliability.md)
#
# Environment: FUZZ_BUILD_DIR (default build-fuzz), FUZZ_RUNS, FUZZ_SECONDS (time per target,
# instead of runs; with FUZZ_RUNS too, whichever limit comes first), FUZZ_MERGE=1 (afterwards, merge the inputs that add coverage into
# fuzz/corpus/<target>/ with libFuzzer's -merge=1, so that the next run starts where this one
# stopped; commit them), FUZZ_NO_BUILD=1 (use the fuzzers already built, e.g. for a second
# campaign started beside a running one), FUZZ_TIMEOUT (seconds one input may take before it
# counts as a hang, default 30; a campaign at nice 19 on a loaded shared machine needs more: there
# an input of 0.6 s CPU took 34 s of wall clock), FUZZ_FORK=N (libFuzzer's fork mode: N worker
# processes sharing the corpus, for a campaign on a many-core machine; crashes, timeouts and
# out-of-memory inputs still stop the run). Arguments: target names (default: all).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${FUZZ_BUILD_DIR:-build-fuzz}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_urdf fuzz_srdf fuzz_scene fuzz_trajectory fuzz_mesh fuzz_cloud)

# Default executions per target, sized so that all five take a few minutes in all on 2 cores
# (measured rates on a loaded 2-core machine: urdf ~430/s, srdf ~420/s, trajectory ~830/s,
# scene ~55/s (it samples surfaces and builds hulls), mesh ~10/s once its corpus holds large
# files (assimp, then the scene loader twice)).
declare -A default_runs=([fuzz_urdf]=20000 [fuzz_srdf]=15000 [fuzz_scene]=3000
                         [fuzz_trajectory]=10000 [fuzz_mesh]=2000 [fuzz_cloud]=2000)

if [ -z "${FUZZ_NO_BUILD:-}" ]; then
  CC=${CC:-clang} CXX=${CXX:-clang++} cmake -S . -B "$build" -G Ninja \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMANIPCD_WITH_CUDA=OFF -DMANIPCD_BUILD_TESTS=OFF \
    -DMANIPCD_BUILD_FUZZERS=ON >/dev/null
  cmake --build "$build" --target "${targets[@]}" -j"$(nproc)"
fi

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
export LSAN_OPTIONS=suppressions=$PWD/fuzz/lsan.supp
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1

failed=()
total=0
summary=""
for t in "${targets[@]}"; do
  work="$build/fuzz-work/$t" artifacts="$build/fuzz-artifacts/$t"
  mkdir -p "$work" "$artifacts"
  # Both FUZZ_RUNS and FUZZ_SECONDS: whichever comes first.
  limit=()
  [ -z "${FUZZ_SECONDS:-}" ] || limit+=(-max_total_time="$FUZZ_SECONDS")
  [ -n "${FUZZ_SECONDS:-}" ] && [ -z "${FUZZ_RUNS:-}" ] || limit+=(-runs="${FUZZ_RUNS:-${default_runs[$t]}}")
  log="$build/fuzz-work/$t.log"
  start=$SECONDS
  set +e
  fork=()
  [ -z "${FUZZ_FORK:-}" ] || fork=(-fork="$FUZZ_FORK" -ignore_crashes=0 -ignore_timeouts=0 -ignore_ooms=0)
  "$build/fuzz/$t" "${limit[@]}" "${fork[@]}" -timeout="${FUZZ_TIMEOUT:-30}" -rss_limit_mb=2048 -max_len=16384 \
    -artifact_prefix="$artifacts/" -print_final_stats=1 "$work" "fuzz/corpus/$t" >"$log" 2>&1
  rc=$?
  set -e
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  # Fork mode prints no final stats: its status lines "#<total executions>: cov: ..." count them.
  [ -n "$runs" ] || runs=$(sed -n 's/^#\([0-9][0-9]*\): cov:.*/\1/p' "$log" | tail -1)
  runs=${runs:-0}
  total=$((total + runs))
  line=$(printf '%-16s %8s executions  %4ss  corpus %s' "$t" "$runs" "$((SECONDS - start))" \
         "$(find "$work" -type f | wc -l)")
  if [ -n "${FUZZ_MERGE:-}" ] && [ $rc -eq 0 ]; then
    before=$(find "fuzz/corpus/$t" -type f | wc -l)
    "$build/fuzz/$t" -merge=1 -timeout="${FUZZ_TIMEOUT:-30}" -rss_limit_mb=2048 -max_len=16384 "fuzz/corpus/$t" \
      "$work" >"$build/fuzz-work/$t.merge.log" 2>&1 || rc=$?
    line+="  merged: fuzz/corpus/$t $before -> $(find "fuzz/corpus/$t" -type f | wc -l) files"
  fi
  if [ $rc -ne 0 ]; then
    line+="  FAILED (rc $rc, log $log)"
    failed+=("$t")
    grep -E "ERROR|SUMMARY|fuzz:|Test unit written" "$log" | head -5 >&2 || true
  fi
  echo "run-fuzzers: $line"
  summary+="$line"$'\n'
done
echo "run-fuzzers: summary ($total executions in all)"
printf '%s' "$summary"
if [ ${#failed[@]} -gt 0 ]; then
  echo "run-fuzzers: FAILED: ${failed[*]} (inputs under $build/fuzz-artifacts/)" >&2
  exit 1
fi
