#!/usr/bin/env bash
# Installs the peers too, builds, and runs the benchmarks: ours, then the side-by-side ones.
# Usage: scripts/bench.sh [google-benchmark flags, e.g. --benchmark_filter=Read]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --peers
cmake --preset release -DCOLORSURF_BUILD_BENCH=ON -DCOLORSURF_BUILD_TESTS=OFF >/dev/null
cmake --build --preset release -j "$(nproc)"
build/release/bench/colorsurf_bench "$@"
for peer in build/release/bench/peers/colorsurf_peers_*; do
  [[ -x "$peer" ]] && "$peer" "$@"
done
