#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The installed package as a user gets it (issue 30), one check a run:
#   install     cmake --install into PREFIX (the other checks' fixture) and a synth scan there
#   cmake       examples/consumer configured with find_package(colorsurf) against PREFIX,
#               built and run on the scan; its mesh loads in the installed colorsurf
#   pkg-config  the same consumer compiled with `pkg-config --cflags --libs colorsurf`
#   deb         cpack -G DEB; the package's fields; extracted into an empty directory, its
#               colorsurf --version prints the version and its colorsurf.pc points inside it
# Usage: install_test.sh MODE PREFIX BUILD_DIR SOURCE_DIR VERSION CMAKE CPACK CXX GENERATOR
#                        MAKE_PROGRAM
set -euo pipefail

mode=$1 prefix=$2 build=$3 source=$4 version=$5 cmake=$6 cpack=$7 cxx=$8 generator=$9
make_program=${10}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/colorsurf-install-$mode.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

fail() {
  echo "install test '$mode': FAILED: $*" >&2
  exit 1
}
# Runs a command with its output in a log, shown only when it fails.
quietly() {
  local status=0
  "$@" >"$tmp/log" 2>&1 || status=$?
  if ((status != 0)); then
    cat "$tmp/log" >&2
    fail "exit $status from: $*"
  fi
}

# Installs the build into $prefix and checks what is there: the tools, no test or benchmark
# programs, and no path into the source or build tree.
install_prefix() {
  rm -rf "$prefix"
  quietly "$cmake" --install "$build" --prefix "$prefix"
  [[ -x $prefix/bin/colorsurf ]] || fail "cmake --install put no bin/colorsurf in $prefix"
  local extra
  extra=$(find "$prefix/bin" -mindepth 1 ! -name colorsurf ! -name colorsurf-view)
  [[ -z $extra ]] || fail "installed programs that are not the tools: $extra"
  for f in colorsurfConfig.cmake colorsurfConfigVersion.cmake colorsurfTargets.cmake; do
    [[ -f $prefix/lib/cmake/colorsurf/$f ]] || fail "no lib/cmake/colorsurf/$f installed"
  done
  [[ -f $prefix/lib/pkgconfig/colorsurf.pc ]] || fail "no lib/pkgconfig/colorsurf.pc installed"
  [[ -f $prefix/include/colorsurf/pipeline/step.h ]] || fail "no headers in include/colorsurf"
  if grep -rlF -e "$source" -e "$build" "$prefix/lib/cmake" "$prefix/lib/pkgconfig"; then
    fail "the installed package files above name the source or build tree"
  fi
}

# A small scan with spikes, made by the installed colorsurf.
make_scan() {
  quietly "$prefix/bin/colorsurf" synth "$prefix/scan.ply" --lines 40 --points-per-line 120 \
    --spikes 0.01 --seed 3 -q
}

# The install check's prefix, for the consumers (ctest runs it first: a fixture).
need_prefix() {
  [[ -f $prefix/scan.ply ]] || fail "nothing installed in $prefix: run the 'install' check first"
}

# Runs the consumer built at $1 and checks its mesh: counts > 0, and it loads in colorsurf info.
run_consumer() {
  local exe=$1 out=$tmp/mesh.ply
  "$exe" "$prefix/scan.ply" "$out" >"$tmp/run.txt" 2>&1 ||
    { cat "$tmp/run.txt" >&2; fail "the consumer failed"; }
  cat "$tmp/run.txt"
  local last faces
  last=$(tail -n 1 "$tmp/run.txt")
  [[ $last =~ ^.*mesh\.ply:\ ([0-9]+)\ points,\ ([0-9]+)\ faces$ ]] ||
    fail "the consumer's last line is not 'OUT: N points, M faces': $last"
  ((BASH_REMATCH[1] > 0 && BASH_REMATCH[2] > 0)) || fail "the consumer wrote an empty mesh: $last"
  faces=${BASH_REMATCH[2]}
  quietly "$prefix/bin/colorsurf" info "$out" --json
  grep -q "\"faces\": *${faces}[,}]" "$tmp/log" ||
    { cat "$tmp/log" >&2; fail "colorsurf info does not read $faces faces in the mesh"; }
}

case $mode in
install)
  install_prefix
  make_scan
  ;;
cmake)
  need_prefix
  gen=(-G "$generator")
  [[ -n $make_program ]] && gen+=(-DCMAKE_MAKE_PROGRAM="$make_program")
  quietly "$cmake" -S "$source/examples/consumer" -B "$tmp/build" "${gen[@]}" \
    -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" \
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_CXX_FLAGS="-Wall -Wextra -Werror"
  found=$(sed -n 's/^colorsurf_DIR:PATH=//p' "$tmp/build/CMakeCache.txt")
  [[ $found == "$prefix/lib/cmake/colorsurf" ]] ||
    fail "find_package(colorsurf) found '$found', not the package installed in $prefix"
  quietly "$cmake" --build "$tmp/build"
  run_consumer "$tmp/build/consumer"
  ;;
pkg-config)
  need_prefix
  export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
  pkg-config --print-errors --exists colorsurf || fail "pkg-config does not find colorsurf"
  [[ $(pkg-config --modversion colorsurf) == "$version" ]] ||
    fail "pkg-config says colorsurf $(pkg-config --modversion colorsurf), not $version"
  read -ra flags <<<"$(pkg-config --cflags --libs colorsurf)"
  echo "pkg-config --cflags --libs colorsurf: ${flags[*]}"
  quietly "$cxx" -std=c++20 -Wall -Wextra -Werror "$source/examples/consumer/main.cpp" \
    "${flags[@]}" -o "$tmp/consumer"
  run_consumer "$tmp/consumer"
  ;;
deb)
  quietly "$cpack" -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/out"
  deb=$tmp/out/colorsurf_${version}_$(dpkg --print-architecture).deb
  [[ -f $deb ]] || fail "cpack made no $(basename "$deb"): $(ls "$tmp/out")"
  dpkg-deb -I "$deb" >"$tmp/info.txt" || fail "dpkg-deb -I cannot read $deb"
  cat "$tmp/info.txt"
  grep -qx ' Package: colorsurf' "$tmp/info.txt" || fail "the package is not named colorsurf"
  grep -qx " Version: $version" "$tmp/info.txt" || fail "the package's version is not $version"
  grep -q '^ Depends: .*libtbb' "$tmp/info.txt" || fail "the package does not depend on TBB"
  grep -q '^ Maintainer: ' "$tmp/info.txt" || fail "the package has no maintainer"
  mkdir "$tmp/root"
  dpkg-deb -x "$deb" "$tmp/root" || fail "dpkg-deb -x cannot extract $deb"
  printed=$("$tmp/root/usr/bin/colorsurf" --version) || fail "usr/bin/colorsurf --version failed"
  [[ $printed == "colorsurf $version" ]] ||
    fail "usr/bin/colorsurf --version printed '$printed', not 'colorsurf $version'"
  echo "usr/bin/colorsurf --version: $printed"
  [[ -f $tmp/root/usr/lib/cmake/colorsurf/colorsurfConfig.cmake ]] ||
    fail "the package holds no usr/lib/cmake/colorsurf/colorsurfConfig.cmake"
  # The .pc file finds its prefix from where it lies: inside the extracted tree.
  cflags=$(PKG_CONFIG_PATH=$tmp/root/usr/lib/pkgconfig pkg-config --cflags-only-I colorsurf)
  [[ $cflags == *"-I$tmp/root/usr/lib/pkgconfig/../../include"* ]] ||
    fail "the package's colorsurf.pc gives '$cflags', not its own usr/include"
  ;;
*)
  fail "unknown mode (install, cmake, pkg-config or deb)"
  ;;
esac
echo "install test '$mode': passed"
