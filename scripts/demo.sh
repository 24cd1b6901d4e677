#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install, build, run `colorsurf process` on the
# built-in sample scan. Outputs land in ./out/. Usage: scripts/demo.sh [extra process flags]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release -DCOLORSURF_BUILD_TESTS=OFF -DCOLORSURF_BUILD_BENCH=OFF >/dev/null
cmake --build --preset release
build/release/cli/colorsurf process -o out "$@"
