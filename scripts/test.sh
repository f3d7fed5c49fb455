#!/usr/bin/env bash
# The test suite: installs what is missing, builds, and runs every test through ctest. Arguments
# are passed to CMake (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh "$@"
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j"$(nproc)"
