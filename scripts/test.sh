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

echo "== ASan + UBSan build (clang) and tests"
cmake --preset asan-ubsan >/dev/null
cmake --build --preset asan-ubsan -j "$jobs"
ctest --preset asan-ubsan -j "$jobs"

# The sanitizer build is clang's and holds the fuzzers too: one more compile of the library
# instead of two (a third of the test command's time went to a separate fuzz build).
echo "== fuzzing each reader (the clang ASan+UBSan build)"
scripts/fuzz.sh "${COLORSURF_FUZZ_SECONDS:-15}"
