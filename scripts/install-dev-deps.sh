#!/usr/bin/env bash
# Developer and CI tools beyond scripts/install-deps.sh: clang 14, and libclang-rt-14-dev with
# libFuzzer and the ASan, UBSan and TSan runtimes (clang does not depend on it, so it is named).
# Only what is missing is installed; apt-get runs as root, through sudo otherwise.
set -euo pipefail
exec "$(dirname "$0")/apt-install-missing.sh" install-dev-deps clang libclang-rt-14-dev
