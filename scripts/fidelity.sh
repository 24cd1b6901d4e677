#!/usr/bin/env bash
# The main job against its input and its peers at the same face budget (issue 26,
# docs/FIDELITY.md). For each test scan: the full-resolution mesh (`colorsurf mesh`), the default
# `colorsurf process`, and at process's face count colorsurf `decimate`, meshoptimizer and
# Open3D's quadric decimation of that full-resolution mesh; each measured against the
# full-resolution mesh by ../shared/tools (color error at the exact closest point, distances,
# coverage from the sensor, boundary loops). Needs a release build with the peers
# (scripts/setup.sh --peers; python3-open3d). Usage: scripts/fidelity.sh [WORKDIR]
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
cs=$root/build/release/cli/colorsurf
meshopt=$root/build/release/bench/peers/colorsurf_meshopt_decimate
tools=$root/../shared/tools
py=/usr/bin/python3
work=${1:-$(mktemp -d)}
mkdir -p "$work"
cd "$work"

scans=(
  "depth:synth depth.ply --mode depth"
  "depth-q2:synth depthq2.ply --mode depth --quantization 2 --dropouts 0.05 --seed 2"
  "depth-white:synth depthw.ply --mode depth --noise-correlation 0 --seed 3"
  "translating:synth trans.ply --mode translating --object flowerpot --noise 0.05 --spikes 0.002"
  "rotating:synth rot.ply --mode rotating --object vase --noise 0.02 --spikes 0.002 --platform --broken-lines 4"
)
field() { $py -c "import json,sys; d=json.load(sys.stdin); print(d$1)"; }
printf "%-12s %-10s %9s %8s %9s %9s %9s %7s\n" scan result faces color dmean dmax coverage loops
for entry in "${scans[@]}"; do
  name=${entry%%:*}
  args=${entry#*:}
  out=$(echo "$args" | awk '{print $2}')
  $cs $args -q
  $cs mesh "$out" raw.ply -q
  $cs process "$out" -o "p_$name" -q --json > p.json
  faces=$(field "['output_faces']" < p.json)
  cp "p_$name/${out%.ply}_processed.ply" process.ply
  $cs decimate raw.ply decimate.ply --faces "$faces" -q
  $meshopt raw.ply meshopt.ply "$faces" > /dev/null
  $py "$root/scripts/fidelity/open3d_decimate.py" raw.ply open3d.ply "$faces" > /dev/null
  eye=0,0,0
  [[ $name == translating ]] && eye=0,-300,50
  [[ $name == rotating ]] && eye=300,0,50
  for r in raw process decimate meshopt open3d; do
    e=$($py "$tools/meshmeasure.py" strip-error raw.ply $r.ply)
    s=$($py "$tools/meshmeasure.py" solid-angle $r.ply $eye)
    st=$($py "$tools/meshcheck.py" stats $r.ply)
    printf "%-12s %-10s %9s %8.3f %9.3g %9.3g %9.4f %7s\n" "$name" "$r" \
      "$(echo "$st" | field "['faces']")" \
      "$(echo "$e" | field "['color_error_mean']")" \
      "$(echo "$e" | field "['distance_mean']")" \
      "$(echo "$e" | field "['distance_max']")" \
      "$(echo "$s" | field "['solid_angle']")" \
      "$(echo "$st" | field "['boundary_components']")"
  done
done
