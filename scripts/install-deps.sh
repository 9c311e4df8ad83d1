#!/usr/bin/env bash
# Installs the Debian 12 packages manipcd needs, only those missing (idempotent).
# Runs apt-get as root, through sudo otherwise.
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config
  libeigen3-dev libbullet-dev liburdfdom-dev libassimp-dev libyaml-cpp-dev libqhull-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev libgmock-dev
  libosmesa6-dev libpng-dev
  libfcl-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null; then
  as_root=(sudo)
else
  echo "install-deps: missing packages (${missing[*]}) and neither root nor sudo available" >&2
  exit 1
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
