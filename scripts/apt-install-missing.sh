#!/usr/bin/env bash
# usage: apt-install-missing.sh LABEL PACKAGE...
# Installs those of the given Debian packages that are missing (idempotent), running apt-get as
# root, through sudo otherwise. Shared by install-deps.sh and install-dev-deps.sh.
set -euo pipefail
label=$1
shift
packages=("$@")

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "$label: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null; then
  as_root=(sudo)
else
  echo "$label: missing packages (${missing[*]}) and neither root nor sudo available" >&2
  exit 1
fi
echo "$label: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
