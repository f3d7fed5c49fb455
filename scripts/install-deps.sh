#!/usr/bin/env bash
# Installs the Debian bookworm packages amrrt builds with, if any is missing.
set -euo pipefail
packages=(cmake ninja-build g++ pkg-config
  libeigen3-dev libfcl-dev libccd-dev libompl-dev libnlopt-cxx-dev libnlopt-dev
  libyaml-cpp-dev nlohmann-json3-dev libboost-dev libpng-dev
  libgtest-dev libgmock-dev libbenchmark-dev librsvg2-bin ompl-demos)
# `install-deps.sh fuzz` adds the fuzz build's compiler and libFuzzer (.ci/run, docs/reliability.md).
[ "${1:-}" = fuzz ] && packages+=(clang-14 libclang-rt-14-dev libfuzzer-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "installing: ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
