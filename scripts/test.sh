#!/usr/bin/env bash
# Installs, builds and runs every test: the release build, the ASan+UBSan build, and each
# reader's fuzzer for a bounded time. Usage: scripts/test.sh [--quick]  (--quick: release only)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs=$(nproc)

echo "== layering (DESIGN.md's arrows)"
scripts/check_layers.sh

echo "== release build and tests"
cmake --preset release -DCOLORSURF_BUILD_BENCH=ON -DCOLORSURF_BUILD_TESTS=ON >/dev/null
cmake --build --preset release -j "$jobs"
ctest --preset release -j "$jobs"
[[ "${1:-}" == "--quick" ]] && exit 0

echo "== ASan + UBSan build and tests"
cmake --preset asan-ubsan >/dev/null
cmake --build --preset asan-ubsan -j "$jobs"
ctest --preset asan-ubsan -j "$jobs"

# The fuzz build is clang's: it compiles the whole library (core, io, scan, mesh, pipeline) as
# well as the fuzzers, beside the GCC builds above.
echo "== fuzzing each reader (clang build of the library)"
scripts/fuzz.sh "${COLORSURF_FUZZ_SECONDS:-20}"
