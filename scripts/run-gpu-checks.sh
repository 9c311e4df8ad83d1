#!/usr/bin/env bash
# Runs ON the device machine, from the repository root, with .device-bundle/ carried (built here by
# scripts/make-device-bundle.sh): GPU tests, compute-sanitizer memcheck and racecheck on them, the
# benchmark table. Logs go to $OUT (at most 8 files come back: keep this list short).
#   scripts/run-gpu-checks.sh [bench args...]     (default: all three scenes and --synthetic)
# The bundle is the folder this script sits in when it has a bin/ (the bundle carries a copy:
# BUNDLE/run-gpu-checks.sh), else MANIPCD_DEVICE_BUNDLE, else .device-bundle/.
# SKIP_VARIANTS=1 skips the reruns of test_gpu_exact under the exact kernel's other variants
# (EXACT_VARIANTS lists them). ALLOW_SKIP=1 accepts skipped tests; by default a skipped test on the device fails the run (the
# GPU tests skip only without a usable GPU, which on the device machine is an error).
# Exit status: 0 when every test binary, memcheck and racecheck run passed and nothing skipped.
# Environment: SKIP_TESTS, SKIP_BENCH, SKIP_SAN, SKIP_RACE skip a part (a device call is at most 10 minutes:
# split a full run in two); SAN_TESTS="test_a test_b" limits memcheck to those binaries;
# RACE_TEST/RACE_FILTER choose the racecheck run; T_TESTS, T_BENCH, T_MEMCHECK,
# T_MEMCHECK_RESIDENT, T_RACECHECK are the timeouts in seconds.
set -uo pipefail
root=$(pwd)
# At most 8 files come back from the device: logs are written to a scratch folder and shipped as
# one logs.tgz, beside env.txt, bench.md and summary.txt.
final=${OUT:-$root/out}
mkdir -p "$final"
out=$(mktemp -d)
here=$(cd "$(dirname "$0")" && pwd)
if [ -d "$here/bin" ]; then bundle=$here; else bundle=${MANIPCD_DEVICE_BUNDLE:-$root/.device-bundle}; fi
status=0
export LD_LIBRARY_PATH=$bundle/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
sysstd=$(ldconfig -p 2>/dev/null | awk '/libstdc\+\+\.so\.6 / {print $NF; exit}')
if [ -z "$sysstd" ] || ! grep -aq GLIBCXX_3.4.30 "$sysstd"; then
  export LD_LIBRARY_PATH=$LD_LIBRARY_PATH:$bundle/lib-fallback
fi
# The test binaries were built with absolute asset paths of the build machine.
built_assets=$(cat "$bundle/assets-path-at-build" 2>/dev/null || echo /work/main/assets)
if [ ! -e "$built_assets" ]; then
  mkdir -p "$(dirname "$(dirname "$built_assets")")"
  ln -sfn "$root" "$(dirname "$built_assets")"
fi
export MANIPCD_ASSETS_DIR=$root/assets
export PATH=$PATH:/usr/local/cuda/bin
san=$(command -v compute-sanitizer || ls /usr/local/cuda*/bin/compute-sanitizer /usr/local/cuda*/compute-sanitizer/compute-sanitizer 2>/dev/null | head -1 || true)
[ -n "$san" ] || san=$(find /usr /opt -name compute-sanitizer -type f -perm -u+x 2>/dev/null | head -1)

{
  date -u
  nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.sm,clocks.max.sm,power.limit --format=csv
  nvidia-smi | head -15
  nvcc --version | tail -2
  uname -r
  echo "LD_LIBRARY_PATH=$LD_LIBRARY_PATH"
  ldd "$bundle/bin/manipcd_gpu_bench" | grep "not found" || echo "all libraries found"
  cat "$bundle/commit" 2>/dev/null
} > "$out/env.txt" 2>&1
cat "$out/env.txt"

summary=()
# What has been gathered so far goes to $OUT after every phase, so a run cut off at the device's
# time limit still returns the finished phases' logs.
ship() {
  printf '%s\n' "${summary[@]}" > "$final/summary.txt"
  cp "$out/env.txt" "$final/" 2>/dev/null
  cp "$out/bench.md" "$final/" 2>/dev/null
  tar czf "$final/logs.tgz" -C "$out" .
}
tests=()
for t in "$bundle"/bin/test_*; do [ -x "$t" ] && tests+=("$t"); done
if [ ${#tests[@]} -gt 0 ] && [ -z "${SKIP_TESTS:-}" ]; then
  echo "== tests =="
  for t in "${tests[@]}"; do
    n=$(basename "$t")
    timeout "${T_TESTS:-150}" "$t" --gtest_output=xml:"$out/$n.xml" > "$out/$n.log" 2>&1
    rc=$?
    [ "$rc" -eq 0 ] || status=1
    skipped=$(grep -cE '^\[  SKIPPED \] [A-Za-z]' "$out/$n.log")
    if [ "$skipped" -gt 0 ] && [ -z "${ALLOW_SKIP:-}" ]; then
      status=1
      summary+=("$n: $skipped tests SKIPPED on the device (a failure here; ALLOW_SKIP=1 accepts it)")
    fi
    summary+=("$n rc=$rc: $(grep -E '^\[  (PASSED|FAILED|SKIPPED) ' "$out/$n.log" | tr '\n' ' ')")
    grep -E "^\[ +(FAILED|SKIPPED) +\]|flips|contacts \]|certified\]|dispatch \]|PASSED|FAILED" "$out/$n.log" | tail -30
  done
  if [ -x "$bundle/bin/test_gpu_exact" ] && [ -z "${SKIP_VARIANTS:-}" ]; then
    # The exact kernel's other variants (cuda/exact_launch.h; the default ran above): the
    # near-contact and single checks and two batch sizes on every scene.
    for v in ${EXACT_VARIANTS:-1s 1w 3s 3w 4s}; do
      MANIPCD_GPU_EXACT_VARIANT=$v timeout "${T_TESTS:-150}" "$bundle/bin/test_gpu_exact" \
        --gtest_filter='GpuExact.*:*GpuExactBatch*B33*:*GpuExactBatch*B1000' > "$out/test_gpu_exact-$v.log" 2>&1
      rc=$?
      [ "$rc" -eq 0 ] || status=1
      grep -qE '^\[  SKIPPED \] [A-Za-z]' "$out/test_gpu_exact-$v.log" && [ -z "${ALLOW_SKIP:-}" ] && status=1
      summary+=("test_gpu_exact MANIPCD_GPU_EXACT_VARIANT=$v rc=$rc: $(grep -E '^\[  (PASSED|FAILED|SKIPPED) ' "$out/test_gpu_exact-$v.log" | tr '\n' ' ')")
    done
  fi
  if [ -x "$bundle/bin/test_gpu" ]; then
    # check() launches a captured graph by default; the plain launch stays selectable (the
    # benchmark times both), so its answers are checked too.
    MANIPCD_GPU_SINGLE_CHECK=launch timeout "${T_TESTS:-150}" "$bundle/bin/test_gpu" \
      --gtest_filter='*GpuSingle*:*GpuOptions*:*GpuFallback*' > "$out/test_gpu-launch.log" 2>&1
    rc=$?
    [ "$rc" -eq 0 ] || status=1
    summary+=("test_gpu single checks (MANIPCD_GPU_SINGLE_CHECK=launch) rc=$rc: $(grep -E '^\[  (PASSED|FAILED|SKIPPED) ' "$out/test_gpu-launch.log" | tr '\n' ' ')")
  fi
fi

ship
if [ -z "${SKIP_BENCH:-}" ]; then
  echo "== bench =="
  args=("$@")
  [ ${#args[@]} -gt 0 ] || args=(--synthetic --scene scene1 --scene scene2 --scene scene3)
  timeout "${T_BENCH:-150}" "$bundle/bin/manipcd_gpu_bench" "${args[@]}" --out "$out/bench.md" > "$out/bench.log" 2>&1
  rc=$?
  [ "$rc" -eq 0 ] || status=1
  summary+=("bench rc=$rc")
  ship
fi
if [ ${#tests[@]} -gt 0 ]; then
  if [ -n "$san" ] && [ -z "${SKIP_SAN:-}" ]; then
    san_tests=("${tests[@]}")
    if [ -n "${SAN_TESTS:-}" ]; then  # e.g. SAN_TESTS="test_gpu_contacts test_gpu_distance"
      san_tests=()
      for n in $SAN_TESTS; do san_tests+=("$bundle/bin/$n"); done
    fi
    for t in "${san_tests[@]}"; do
      n=$(basename "$t")
      # Large batches are left to the plain run: instrumentation makes them minutes long. The
      # resident kernel gets a run of its own below (if the tool serialised a copy behind the
      # spinning kernel, that run would time out, not this one).
      filt='-*B100000*:*MovedObstacle*:*Resident*'
      echo "== memcheck $n =="
      timeout "${T_MEMCHECK:-120}" "$san" --tool memcheck --leak-check full --error-exitcode 3 "$t" \
        --gtest_filter="$filt" > "$out/memcheck-$n.log" 2>&1
      rc=$?
      [ "$rc" -eq 0 ] || status=1
      summary+=("memcheck $n rc=$rc: $(grep -E 'ERROR SUMMARY|LEAK SUMMARY|^\[  (PASSED|FAILED) ' "$out/memcheck-$n.log" | tr '\n' ' ')")
    done
    if [ -x "$bundle/bin/test_gpu_contacts" ] && [[ " ${SAN_TESTS:-test_gpu_contacts} " == *" test_gpu_contacts "* ]]; then
      echo "== memcheck resident =="
      timeout "${T_MEMCHECK_RESIDENT:-120}" "$san" --tool memcheck --leak-check full --error-exitcode 3 \
        "$bundle/bin/test_gpu_contacts" --gtest_filter='*Resident*' > "$out/memcheck-resident.log" 2>&1
      rc=$?
      [ "$rc" -eq 0 ] || status=1
      summary+=("memcheck resident rc=$rc: $(grep -E 'ERROR SUMMARY|LEAK SUMMARY|^\[  (PASSED|FAILED) ' "$out/memcheck-resident.log" | tr '\n' ' ')")
    fi
    ship
    if [ -z "${SKIP_RACE:-}" ]; then
      echo "== racecheck =="
      timeout "${T_RACECHECK:-100}" "$san" --tool racecheck --racecheck-report all --error-exitcode 3 \
        "$bundle/bin/${RACE_TEST:-test_gpu}" \
        --gtest_filter="${RACE_FILTER:-*_B1:*_B32:*GpuSingle*:*GpuFallback*:*GpuOptions*}" > "$out/racecheck.log" 2>&1
      rc=$?
      [ "$rc" -eq 0 ] || status=1
      summary+=("racecheck rc=$rc: $(grep -E 'RACECHECK SUMMARY|ERROR SUMMARY' "$out/racecheck.log" | tr '\n' ' ')")
    fi
  elif [ -n "${SKIP_SAN:-}" ]; then
    summary+=("sanitizers skipped (SKIP_SAN)")
  else
    summary+=("compute-sanitizer not found")
  fi
fi
if command -v cuobjdump > /dev/null; then
  cuobjdump -sass "$bundle/bin/manipcd_gpu_bench" 2>/dev/null |
    awk '/Function : .*checkBatchKernelILb0/ {p=1} /Function : .*checkBatchKernelILb1/ {p=0} p' > "$out/sass.txt"
fi
echo "== summary =="
printf '%s\n' "${summary[@]}"
cat "$out/bench.md" 2>/dev/null || tail -30 "$out/bench.log"
ship
echo "overall status $status" | tee -a "$final/summary.txt"
exit $status
