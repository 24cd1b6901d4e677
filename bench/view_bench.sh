#!/usr/bin/env bash
# Start to a written 1024x768 screenshot of one mesh, whole commands side by side, interleaved
# rounds (issue 29): colorsurf render (EGL, no X server), colorsurf-view --screenshot (a GLFW
# window on Xvfb), view3dscene and f3d (Debian packages, on the same Xvfb), all on Mesa's
# llvmpipe. Usage: bench/view_bench.sh MESH.ply [ROUNDS]  (needs build/release, xvfb, f3d,
# view3dscene: scripts/setup.sh --peers). The GLB copy of the mesh is what view3dscene reads.
set -euo pipefail
mesh=$(realpath "$1")
rounds=${2:-5}
root=$(cd "$(dirname "$0")/.." && pwd)
cs=$root/build/release/cli/colorsurf
view=$root/build/release/viewer/colorsurf-view
work=$(mktemp -d)
trap 'kill $xvfb 2>/dev/null || true; rm -rf "$work"' EXIT
"$cs" convert "$mesh" "$work/mesh.glb" -q
Xvfb :87 -screen 0 1600x1200x24 >/dev/null 2>&1 &
xvfb=$!
sleep 1
export DISPLAY=:87
declare -A commands=(
  [colorsurf render ply]="$cs render $mesh $work/a.png --size 1024x768 -q"
  [colorsurf-view ply]="$view $mesh --screenshot $work/b.png --size 1024x768"
  [colorsurf-view glb]="$view $work/mesh.glb --screenshot $work/c.png --size 1024x768"
  [f3d ply]="f3d $mesh --output $work/d.png --resolution 1024,768"
  [f3d glb]="f3d $work/mesh.glb --output $work/e.png --resolution 1024,768"
  [view3dscene glb]="view3dscene $work/mesh.glb --geometry 1024x768 --screenshot 0 $work/f.png"
)
names=("colorsurf render ply" "colorsurf-view ply" "colorsurf-view glb" "f3d ply" "f3d glb"
       "view3dscene glb")
declare -A times=()
for ((r = 1; r <= rounds; ++r)); do
  for name in "${names[@]}"; do
    start=$(date +%s.%N)
    ${commands[$name]} >/dev/null 2>&1
    end=$(date +%s.%N)
    times[$name]+="$(echo "$end - $start" | bc) "
  done
done
printf "%-22s %s\n" "command" "seconds per round (median)"
for name in "${names[@]}"; do
  sorted=$(tr ' ' '\n' <<<"${times[$name]}" | grep . | sort -n | tr '\n' ' ')
  median=$(tr ' ' '\n' <<<"$sorted" | grep . | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
  printf "%-22s %s(%s)\n" "$name" "$sorted" "$median"
done
