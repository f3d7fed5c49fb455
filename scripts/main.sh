#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the whole pipeline (AM-RRT* path,
# B-spline optimization, s-t speed plan) on the default scene, writing its pictures and JSON to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
mkdir -p out
build/apps/amrrt_motion scenes/normal.yaml --out-dir out
