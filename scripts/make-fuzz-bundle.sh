#!/usr/bin/env bash
# Collects the libFuzzer targets built by scripts/run-fuzzers.sh (build-fuzz/) into a folder that
# the device tool can carry, so that a fuzzing campaign can use the device machine's CPU cores
# (docs/reliability.md): fuzz/<target> (the layout run-fuzzers.sh expects of FUZZ_BUILD_DIR),
# mesh-reader/manipcd-mesh-reader (point MANIPCD_MESH_READER at it), the shared libraries they
# load, debug info stripped (symbols kept for sanitizer reports). The fuzzers link the renderer, whose libOSMesa pulls in LLVM (117 MB) but
# is never called while fuzzing: a stub with its soname stands in for it.
#   scripts/make-fuzz-bundle.sh [targets...]     (default fuzz_scene fuzz_mesh)
# Environment: FUZZ_BUILD_DIR (default build-fuzz), FUZZ_BUNDLE_DIR (default build-fuzzbundle).
# The bundle is also packed as build-fuzzpack/fuzzbundle.tar.xz (about a third of the size, so it
# fits the device tool's carry limit beside the GPU bundle). On the device:
#   tar xJf build-fuzzpack/fuzzbundle.tar.xz
#   FUZZ_BUILD_DIR=build-fuzzbundle FUZZ_NO_BUILD=1 FUZZ_FORK=7 FUZZ_SECONDS=480 \
#     LD_LIBRARY_PATH=$PWD/build-fuzzbundle/lib scripts/run-fuzzers.sh fuzz_scene
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
build=${FUZZ_BUILD_DIR:-build-fuzz}
bundle=${FUZZ_BUNDLE_DIR:-build-fuzzbundle}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_scene fuzz_mesh)
rm -rf "$bundle"
mkdir -p "$bundle/fuzz" "$bundle/mesh-reader" "$bundle/lib"
for t in "${targets[@]}"; do strip --strip-debug -o "$bundle/fuzz/$t" "$build/fuzz/$t"; done
reader=$(find "$build/src" -name manipcd-mesh-reader -type f -perm -u+x | head -1)
strip --strip-debug -o "$bundle/mesh-reader/manipcd-mesh-reader" "$reader"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo 'void manipcd_osmesa_stub(void) {}' > "$tmp/stub.c"
cc -shared -fPIC -Wl,-soname,libOSMesa.so.8 -o "$bundle/lib/libOSMesa.so.8" "$tmp/stub.c"
for exe in "$bundle"/fuzz/* "$bundle/mesh-reader/manipcd-mesh-reader"; do
  LD_LIBRARY_PATH=$bundle/lib ldd "$exe" | awk '/=>/ {print $3}' | while read -r lib; do
    case "$(basename "$lib")" in
      libc.so*|libm.so*|libdl.so*|librt.so*|libpthread.so*|ld-linux*|libOSMesa.so*) ;;
      *) [ -e "$bundle/lib/$(basename "$lib")" ] || strip --strip-unneeded -o "$bundle/lib/$(basename "$lib")" "$lib" ;;
    esac
  done
done
git rev-parse --short HEAD > "$bundle/commit"
mkdir -p build-fuzzpack
tar cJf build-fuzzpack/fuzzbundle.tar.xz "$bundle"
du -sh "$bundle" build-fuzzpack/fuzzbundle.tar.xz
