#!/usr/bin/env bash
# Builds the GPU targets here (nvcc, no GPU needed) and collects what the device machine needs into
# .device-bundle/ (ignored by git, carried by the device tool): the binaries, the non-system
# shared libraries they load (the device image has the CUDA driver and toolkit but none of our
# Debian libraries), and the run script itself (scripts/run-gpu-checks.sh, which finds the bundle
# beside it). assets/ travels with the working tree.
#   scripts/make-device-bundle.sh [build-dir]    (default build-gpu)
# MANIPCD_BUNDLE_DIR puts the bundle elsewhere (default .device-bundle/ here): the device tool
# sends only the session's own checkout, so a bundle built in another worktree is written into a
# folder of that checkout that git ignores, and carried from there.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-gpu}
bundle=${MANIPCD_BUNDLE_DIR:-$root/.device-bundle}
cd "$root"
if [ -z "${MANIPCD_BUNDLE_DIR:-}" ]; then
  # In a worktree .git is a file: the exclude list lives in the common git directory.
  exclude=$(git rev-parse --git-common-dir 2>/dev/null || echo .git)/info/exclude
  mkdir -p "$(dirname "$exclude")"
  grep -qx '/.device-bundle/' "$exclude" 2>/dev/null || echo '/.device-bundle/' >> "$exclude"
fi

if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DMANIPCD_WITH_CUDA=ON -DCMAKE_BUILD_TYPE=Release
fi
# Every GPU test binary (tests/*/test_gpu*) and the benchmark; targets this tree lacks are skipped.
read -r -a wanted <<< "${MANIPCD_BUNDLE_TARGETS:-manipcd_gpu_bench test_gpu test_gpu_exact test_gpu_contacts test_gpu_dispatcher test_gpu_distance test_gpu_cloud test_swept}"
# Every mesh file is read by the helper program (src/geometry/mesh_reader), which the library
# looks for beside the running program: without it no mesh, robot or cloud file loads.
wanted+=(manipcd_mesh_reader)
known=$(ninja -C "$build" -t targets all 2>/dev/null | cut -d: -f1)
targets=()
for t in "${wanted[@]}"; do
  if grep -qx "$t" <<< "$known"; then targets+=("$t"); else echo "bundle: no target $t here, skipped"; fi
done
cmake --build "$build" --target "${targets[@]}" -j"${MANIPCD_BUILD_JOBS:-2}"

rm -rf "$bundle"
mkdir -p "$bundle/bin" "$bundle/lib" "$bundle/lib-fallback"
for t in "${targets[@]}"; do
  f=$(find "$build" -type f -name "$t" -perm -u+x | head -1)
  [ "$t" = manipcd_cli ] && f="$build/sim/manipcd"
  [ "$t" = manipcd_mesh_reader ] && f="$build/src/geometry/manipcd-mesh-reader"
  [ -n "$f" ] && [ -f "$f" ] && cp "$f" "$bundle/bin/"
done

# Libraries of the C runtime and the driver come from the device's own image; everything else
# that ldd resolves is copied. libstdc++/libgcc_s go to lib-fallback, used only when the device's
# libstdc++ is older than ours.
for exe in "$bundle"/bin/*; do
  ldd "$exe" | awk '/=>/ {print $3}' | while read -r lib; do
    [ -n "$lib" ] || continue
    case "$(basename "$lib")" in
      libc.so*|libm.so*|libdl.so*|librt.so*|libpthread.so*|ld-linux*|libcuda.so*|libnvidia*) ;;
      libstdc++.so*|libgcc_s.so*) cp -Ln "$lib" "$bundle/lib-fallback/" ;;
      *) cp -Ln "$lib" "$bundle/lib/" ;;
    esac
  done
done
strip --strip-unneeded "$bundle"/lib/*.so* 2>/dev/null || true
echo "$root/assets" > "$bundle/assets-path-at-build"
cp "$root/scripts/run-gpu-checks.sh" "$bundle/"
{
  git -C "$root" rev-parse --short HEAD
  git -C "$root" rev-parse --abbrev-ref HEAD
  git -C "$root" status --short --untracked-files=no | sed 's/^/  modified: /'
} > "$bundle/commit" 2>/dev/null || true
du -sh "$bundle"
ls -la "$bundle/bin" "$bundle/lib"
