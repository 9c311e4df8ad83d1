#!/usr/bin/env bash
# Installs the Debian 12 packages manipcd needs, only those missing (idempotent).
# Runs apt-get as root, through sudo otherwise.
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config
  libeigen3-dev libbullet-dev liburdfdom-dev libassimp-dev libyaml-cpp-dev libqhull-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev libgmock-dev
  libosmesa6-dev libpng-dev libfreetype-dev fonts-dejavu-core
  libfcl-dev
  libompl-dev
  pybind11-dev python3-dev python3-numpy python3-pytest
)
exec "$(dirname "$0")/apt-install-missing.sh" install-deps "${packages[@]}"
