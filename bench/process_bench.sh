#!/usr/bin/env bash
# The whole default job against the same job as a chain of Open3D 0.16 calls (issue 30), whole
# commands under /usr/bin/time -v, interleaved rounds, on three inputs made by `colorsurf synth`:
# a 1M-point rotating scan, a synthetic depth frame and the built-in sample. Then both results
# measured against the input scan by `colorsurf compare` and by the independent checker
# ../shared/tools/meshmeasure.py strip-error. Builds nothing.
#
#   bench/process_bench.sh [COLORSURF] [OPEN3D_CHAIN]
#
# COLORSURF defaults to build/release/cli/colorsurf, OPEN3D_CHAIN to
# build/release/bench/peers/colorsurf_open3d_chain (bench/peers/open3d_chain.cpp). Environment:
# ROUNDS (3), WORK (the directory for inputs and outputs, default a new one under /tmp), BPA (1:
# also the ball-pivoting chain in each round), BPA_TIMEOUT (seconds a run, 600; one over it ends
# that input's ball pivoting), INPUTS ("scan1m depth sample"), OMP_WAIT_POLICY (see below). Prints the summary (Markdown) and writes WORK/summary.md and .json.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cs=$(realpath "${1:-$root/build/release/cli/colorsurf}")
chain=$(realpath "${2:-$root/build/release/bench/peers/colorsurf_open3d_chain}")
rounds=${ROUNDS:-3}
bpa=${BPA:-1}
bpa_timeout=${BPA_TIMEOUT:-600}
read -ra inputs <<<"${INPUTS:-scan1m depth sample}"
meshmeasure=${MESHMEASURE:-$root/../shared/tools/meshmeasure.py}
python=/usr/bin/python3
work=${WORK:-$(mktemp -d /tmp/process_bench.XXXXXX)}
mkdir -p "$work/in" "$work/runs" "$work/measure"
work=$(realpath "$work")
for tool in "$cs" "$chain" /usr/bin/time "$meshmeasure"; do
  [[ -e $tool ]] || { echo "missing: $tool" >&2; exit 1; }
done
$python -c 'import open3d' 2>/dev/null ||
  { echo "meshmeasure.py strip-error needs python3-open3d (apt-get install python3-open3d)" >&2; exit 1; }

log() { printf '[%s] %s\n' "$(date +%T)" "$*" >&2; }

# The inputs. The 1M-point scan has the built-in sample's noise and spike rate.
log "inputs in $work/in"
[[ -s $work/in/scan1m.ply ]] ||
  "$cs" synth "$work/in/scan1m.ply" --mode rotating --lines 1000 --points-per-line 1000 \
    --noise 0.02 --spikes 0.002 -q
[[ -s $work/in/depth.ply ]] || "$cs" synth "$work/in/depth.ply" --mode depth -q
if [[ ! -s $work/in/sample.ply ]]; then
  "$cs" process -o "$work/in/sample_gen" -q --no-pictures --no-comparison --no-quality \
    --formats ply
  "$cs" convert "$work/in/sample_gen/sample.asc" "$work/in/sample.ply" -q
fi

# The job alone and without the decimate step's own quality report (its distances and color
# error against the step's input, about as long as the decimation).
echo '{"decimate": {"quality": false}}' >"$work/in/no_quality.json"

# How Open3D orients the normals: towards a depth frame's sensor, the origin; a turntable scan's
# scanner circles the object (no single camera location), but every ray comes from outside: away
# from the bounding box's center.
declare -A orient=([scan1m]="--orient away" [depth]="--orient camera --camera 0,0,0"
                   [sample]="--orient away")

# libgomp's default spin-waiting costs Open3D's Poisson up to 14x on this shared 2-core VM when
# anything else runs (125 s instead of 8.6 s on the sample): the chain runs with the passive
# policy, Open3D's best here, unless OMP_WAIT_POLICY is set.
omp_policy=${OMP_WAIT_POLICY:-PASSIVE}

# run LABEL DIR CMD...: CMD under /usr/bin/time -v; stdout to DIR/LABEL.json, the times to
# DIR/LABEL.time, stderr to DIR/LABEL.err.
run() {
  local label=$1 dir=$2
  shift 2
  mkdir -p "$dir"
  /usr/bin/time -v -o "$dir/$label.time" "$@" >"$dir/$label.json" 2>"$dir/$label.err" || {
    echo "failed ($?): $*" >&2
    tail -5 "$dir/$label.err" >&2
    return 1
  }
}
faces_of() { $python -c 'import json,sys; print(json.load(open(sys.argv[1]))["output_faces"])' "$1"; }

declare -A faces=() bpa_failed=()
for ((r = 1; r <= rounds; ++r)); do
  for name in "${inputs[@]}"; do
    in=$work/in/$name.ply
    d=$work/runs/$name
    log "round $r/$rounds: $name"
    run "cs_full_r$r" "$d" "$cs" process "$in" -o "$d/cs_full_r$r" --json
    run "cs_job_r$r" "$d" "$cs" process "$in" -o "$d/cs_job_r$r" --json \
      --no-pictures --no-comparison --no-quality
    run "cs_bare_r$r" "$d" "$cs" process "$in" -o "$d/cs_bare_r$r" --json \
      --no-pictures --no-comparison --no-quality --pipeline "$work/in/no_quality.json"
    [[ -n ${faces[$name]:-} ]] || faces[$name]=$(faces_of "$d/cs_full_r1.json")
    # shellcheck disable=SC2086
    run "o3d_poisson_r$r" "$d" env OMP_WAIT_POLICY="$omp_policy" "$chain" "$in" \
      "$d/o3d_poisson_r$r.ply" --faces "${faces[$name]}" --surface poisson ${orient[$name]}
    # Ball pivoting, while it finishes within BPA_TIMEOUT.
    if [[ $bpa == 1 && -z ${bpa_failed[$name]:-} ]]; then
      # shellcheck disable=SC2086
      run "o3d_bpa_r$r" "$d" timeout "$bpa_timeout" env OMP_WAIT_POLICY="$omp_policy" "$chain" \
        "$in" "$d/o3d_bpa_r$r.ply" --faces "${faces[$name]}" --surface ball-pivoting \
        ${orient[$name]} || {
        bpa_failed[$name]=1
        echo "{\"failed\": true, \"timeout_s\": $bpa_timeout}" >"$d/o3d_bpa_r$r.json"
      }
    fi
  done
done

# Quality of the first round's results against the input scan, by both measures.
for name in "${inputs[@]}"; do
  in=$work/in/$name.ply
  d=$work/runs/$name
  declare -A results=([cs_full]="$d/cs_full_r1/${name}_processed.ply"
                      [cs_job]="$d/cs_job_r1/${name}_processed.ply"
                      [cs_bare]="$d/cs_bare_r1/${name}_processed.ply"
                      [o3d_poisson]="$d/o3d_poisson_r1.ply" [o3d_bpa]="$d/o3d_bpa_r1.ply")
  for row in cs_full cs_job cs_bare o3d_poisson o3d_bpa; do
    result=${results[$row]}
    [[ -s $result ]] || continue
    m=$work/measure/$name.$row
    if [[ $row == cs_job || $row == cs_bare ]] && cmp -s "$result" "${results[cs_full]}"; then
      echo '{"same_as": "cs_full"}' >"$m.same"
      continue
    fi
    log "measuring $name $row"
    "$cs" compare "$in" "$result" --json >"$m.compare.json"
    $python "$meshmeasure" strip-error "$in" "$result" >"$m.strip.json"
  done
done

WORK=$work ROUNDS=$rounds INPUTS="${inputs[*]}" $python - <<'EOF' | tee "$work/summary.md"
import json, os, re, statistics

work = os.environ["WORK"]
rounds = int(os.environ["ROUNDS"])
inputs = os.environ["INPUTS"].split()
rows = [("cs_full", "colorsurf process (default)"),
        ("cs_job", "colorsurf process --no-pictures --no-comparison --no-quality"),
        ("cs_bare", "the same, decimate without its quality report"),
        ("o3d_poisson", "Open3D chain, Poisson depth 9"),
        ("o3d_bpa", "Open3D chain, ball pivoting")]


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def time_v(path):
    """wall seconds and peak RSS (MB) from /usr/bin/time -v"""
    try:
        text = open(path).read()
    except OSError:
        return None
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", text)
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    if not wall or not rss:
        return None
    seconds = 0.0
    for part in wall.group(1).split(":"):
        seconds = seconds * 60 + float(part)
    return seconds, int(rss.group(1)) / 1024


def steps_of(name, row, r):
    d = f"{work}/runs/{name}"
    if row.startswith("cs"):
        report = load(f"{d}/{row}_r{r}/report.json")
        return None if report is None else [(s["name"], s["ms"]) for s in report["steps"]]
    out = load(f"{d}/{row}_r{r}.json")
    return None if out is None or "steps" not in out else [(s["name"], s["ms"]) for s in out["steps"]]


summary = {}
for name in inputs:
    d = f"{work}/runs/{name}"
    summary[name] = {}
    for row, label in rows:
        if not os.path.exists(f"{d}/{row}_r1.json"):
            continue  # not run (BPA=0)
        good = []  # the rounds that finished
        for r in range(1, rounds + 1):
            out_r, time_r = load(f"{d}/{row}_r{r}.json"), time_v(f"{d}/{row}_r{r}.time")
            if out_r is not None and not out_r.get("failed") and time_r is not None:
                good.append(r)
        out = load(f"{d}/{row}_r1.json")
        if 1 not in good:
            summary[name][row] = {"label": label, "failed": True, "out": out}
            continue
        runs = [time_v(f"{d}/{row}_r{r}.time") for r in good]
        steps = {}
        for r in good:
            for s, ms in steps_of(name, row, r) or []:
                steps.setdefault(s, []).append(ms)
        m = f"{work}/measure/{name}.{row}"
        if os.path.exists(m + ".same"):
            m = f"{work}/measure/{name}.cs_full"
        compare, strip = load(m + ".compare.json"), load(m + ".strip.json")
        summary[name][row] = {
            "label": label,
            "wall_s": [x[0] for x in runs], "rss_mb": [x[1] for x in runs],
            "wall_median": statistics.median(x[0] for x in runs),
            "rss_median": statistics.median(x[1] for x in runs),
            "steps_median_ms": {s: statistics.median(v) for s, v in steps.items()},
            "job_ms_median": statistics.median(
                [sum(ms for _, ms in (steps_of(name, row, r) or [])) for r in good]),
            "input_points": out.get("input_points"), "output_points": out.get("output_points"),
            "output_faces": out.get("output_faces"),
            "surface_faces": out.get("surface_faces"), "voxel": out.get("voxel"),
            "compare": None if compare is None else {
                "mean_distance": compare["mean_distance"], "hausdorff": compare["hausdorff"],
                "scan_to_result_mean": compare["a_to_b"]["mean"],
                "result_to_scan_mean": compare["b_to_a"]["mean"],
                "result_to_scan_max": compare["b_to_a"]["max"],
                "color_error_mean": (compare.get("color_error") or {}).get("mean")},
            "strip": strip,
        }

with open(f"{work}/summary.json", "w") as f:
    json.dump(summary, f, indent=1)


def fmt(x, digits=4):
    return "—" if x is None else f"{x:.{digits}g}"


for name in inputs:
    s = summary[name]
    print(f"\n### {name}\n")
    base = s.get("cs_full", {}).get("wall_median")
    print("| run | wall s (median; rounds) | peak RSS MB | faces | mean distance | Hausdorff "
          "| result→scan mean / max | color error (compare) | strip-error color "
          "| strip-error distance | Open3D Poisson ÷ this | Open3D BPA ÷ this |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for row, label in rows:
        e = s.get(row)
        if e is None:
            continue
        if e.get("failed"):
            print(f"| {label} | failed or timed out | | | | | | | | | | |")
            continue
        c, t = e["compare"] or {}, e["strip"] or {}
        walls = ", ".join(f"{w:.2f}" for w in e["wall_s"])
        ratios = []
        for peer in ("o3d_poisson", "o3d_bpa"):
            o3d = s.get(peer, {}).get("wall_median")
            ratios.append("" if o3d is None or row.startswith("o3d")
                          else f"{o3d / e['wall_median']:.1f}×")
        print(f"| {label} | {e['wall_median']:.2f} ({walls}) | {e['rss_median']:.0f} "
              f"| {e['output_faces']} | {fmt(c.get('mean_distance'))} | {fmt(c.get('hausdorff'))} "
              f"| {fmt(c.get('result_to_scan_mean'))} / {fmt(c.get('result_to_scan_max'))} "
              f"| {fmt(c.get('color_error_mean'))} | {fmt(t.get('color_error_mean'))} "
              f"| {fmt(t.get('distance_mean'))} | {ratios[0]} | {ratios[1]} |")
    for row, label in rows:
        e = s.get(row)
        if e is None or e.get("failed"):
            continue
        parts = ", ".join(f"{k} {v:.0f}" for k, v in e["steps_median_ms"].items())
        print(f"\n{label}, steps (median ms): {parts}; sum {e['job_ms_median']:.0f} ms")
EOF
log "done: $work/summary.md"
