#!/usr/bin/env bash
# The main job against its input and its peers at the same face budget (issue 26,
# docs/FIDELITY.md). For each test scan: the raw mesh (`colorsurf mesh` of the input), the job's
# full-resolution mesh (`process` without its budget: cleaned, every point meshed), the default
# `colorsurf process`, and at process's face count colorsurf `decimate`, meshoptimizer and
# Open3D's quadric decimation of that full-resolution mesh; each measured against the
# full-resolution mesh (the raw row: against process's result) by ../shared/tools (color error
# at the exact closest point, distances, coverage from the sensor, boundary loops). Distances both ways: the larger mean and the larger
# max (Hausdorff) of input-to-result and result-to-input. Needs a release build with the peers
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
printf "%-12s %-10s %9s %8s %9s %9s %9s %9s %7s\n" scan result faces color dmean hausdorff \
  area_mean coverage loops
for entry in "${scans[@]}"; do
  name=${entry%%:*}
  args=${entry#*:}
  out=$(echo "$args" | awk '{print $2}')
  $cs $args -q
  $cs mesh "$out" raw.ply -q
  # The job's full-resolution mesh (cleaned, before the budget) is the reference the budget is
  # judged against: the peers decimate that same mesh.
  echo '{"decimate": false}' > full.json
  $cs process "$out" -o "f_$name" --pipeline full.json -q
  cp "f_$name/${out%.ply}_processed.ply" full.ply
  $cs process "$out" -o "p_$name" -q --json > p.json
  faces=$(field "['output_faces']" < p.json)
  cp "p_$name/${out%.ply}_processed.ply" process.ply
  $cs decimate full.ply decimate.ply --faces "$faces" -q
  $meshopt full.ply meshopt.ply "$faces" > /dev/null
  $py "$root/scripts/fidelity/open3d_decimate.py" full.ply open3d.ply "$faces" > /dev/null
  eye=0,0,0
  [[ $name == translating ]] && eye=0,-300,50
  [[ $name == rotating ]] && eye=300,0,50
  for r in raw full process decimate meshopt open3d; do
    ref=full.ply
    [[ $r == raw ]] && ref=process.ply # the raw mesh against the job's result: what cleaning did
    # Both ways: the input's vertices to the result (and their colors there), and the result's
    # vertices to the input (a result that covers more than its input is no closer for it).
    e=$($py "$tools/meshmeasure.py" strip-error $ref $r.ply)
    back=$($py "$tools/meshmeasure.py" strip-error $r.ply $ref)
    s=$($py "$tools/meshmeasure.py" solid-angle $r.ply $eye)
    st=$($py "$tools/meshcheck.py" stats $r.ply)
    # And by area, both ways (colorsurf compare: samples on the faces, so a face spanning a
    # hole or an occluding edge counts, which vertex distances do not see).
    area=$($cs compare $ref $r.ply --json | field "['mean_distance']")
    printf "%-12s %-10s %9s %8.3f %9.3g %9.3g %9.3g %9.4f %7s\n" "$name" "$r" \
      "$(echo "$st" | field "['faces']")" \
      "$(echo "$e" | field "['color_error_mean']")" \
      "$(echo "$e $back" | $py -c "import json,sys; a,b=sys.stdin.read().split('} {'); a=json.loads(a+'}'); b=json.loads('{'+b); print(max(a['distance_mean'], b['distance_mean']))")" \
      "$(echo "$e $back" | $py -c "import json,sys; a,b=sys.stdin.read().split('} {'); a=json.loads(a+'}'); b=json.loads('{'+b); print(max(a['distance_max'], b['distance_max']))")" \
      "$area" \
      "$(echo "$s" | field "['solid_angle']")" \
      "$(echo "$st" | field "['boundary_components']")"
  done
done
