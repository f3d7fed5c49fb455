#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs amrrt on the default scene,
# writing its pictures and JSON to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
mkdir -p out
build/apps/amrrt_scene scenes/normal.yaml --svg out/normal.svg --json out/normal.json
