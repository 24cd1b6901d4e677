#!/usr/bin/env bash
# Builds the libFuzzer targets (they are part of the clang ASan+UBSan build, so after the
# sanitizer tests this build has nothing left to do) and runs each for a bounded time, seeded with
# the checked-in fixtures. Fails on the first crash, leak, UB report or timeout.
# Usage: scripts/fuzz.sh [seconds per target, default 20]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
cmake --preset asan-ubsan >/dev/null
cmake --build --preset asan-ubsan -j "$(nproc)"
build=build/asan-ubsan
work=$build/corpus
for target in asc ply ptx pcd camera obj stl off wrl gltf las pipeline mesh fit; do
  corpus="$work/$target"
  mkdir -p "$corpus"
  # Seed with every fixture of this format (good and bad).
  case $target in
    camera | pipeline) extensions=(json) ;;
    mesh | fit) extensions=(none) ;; # random bytes are meshes and points already
    gltf) extensions=(gltf glb) ;;
    *) extensions=("$target") ;;
  esac
  for ext in "${extensions[@]}"; do
    find tests/data fuzz/seeds -type f -name "*.$ext" -exec cp -t "$corpus" {} + 2>/dev/null || true
  done
  echo "-- fuzz_$target for ${seconds}s"
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$build/fuzz/fuzz_$target" "$corpus" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 -artifact_prefix=$build/ 2>&1 | tail -n 12
  echo "fuzz_$target: no crash in ${seconds}s"
done
