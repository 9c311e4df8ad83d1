#!/usr/bin/env bash
# Developer and CI tools beyond scripts/install-deps.sh: clang 14, and libclang-rt-14-dev with
# libFuzzer and the ASan, UBSan and TSan runtimes (clang does not depend on it, so it is named).
# Only what is missing is installed; apt-get runs as root, through sudo otherwise.
set -euo pipefail

packages=(clang libclang-rt-14-dev)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-dev-deps: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null; then
  as_root=(sudo)
else
  echo "install-dev-deps: missing packages (${missing[*]}) and neither root nor sudo available" >&2
  exit 1
fi
echo "install-dev-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
