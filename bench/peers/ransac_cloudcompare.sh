#!/usr/bin/env bash
# CloudCompare 2.11's RANSAC (qRANSAC_SD plugin, `-RANSAC`) on the depth frame that
# colorsurf_ransac_open3d / colorsurf_ransac_pcl write (frame_WxH.xyz and frame_WxH_truth.txt in
# the current folder), scored as they score: the floor y = 1.1 and the table top y = 0.35.
#   bench/peers/ransac_cloudcompare.sh WIDTH HEIGHT [EPSILON [SUPPORT_POINTS [RUNS]]]
# The time is the command's wall time less that of a run that only loads the file (best of RUNS
# each); CloudCompare estimates normals itself first (they are counted).
set -euo pipefail
w=${1:-640} h=${2:-480} eps=${3:-0.02} support=${4:-1000} runs=${5:-3}
stem="frame_${w}x${h}"
[[ -f $stem.xyz ]] || { echo "run colorsurf_ransac_open3d $w $h first" >&2; exit 2; }
export QT_QPA_PLATFORM=offscreen
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
best() { # best wall seconds of $runs runs of "$@"
  local b=1000000 t0 t1 s
  for _ in $(seq "$runs"); do
    rm -rf "$out/cc" && mkdir -p "$out/cc"
    t0=$(date +%s.%N)
    "$@" >"$out/log" 2>&1
    t1=$(date +%s.%N)
    s=$(echo "$t1 - $t0" | bc -l)
    b=$(echo "if ($s < $b) $s else $b" | bc -l)
  done
  echo "$b"
}
load=$(best CloudCompare -SILENT -AUTO_SAVE OFF -O "$stem.xyz")
total=$(best CloudCompare -SILENT -AUTO_SAVE OFF -C_EXPORT_FMT ASC -PREC 9 -O "$stem.xyz" \
  -RANSAC ENABLE_PRIMITIVE PLANE EPSILON_ABSOLUTE "$eps" SUPPORT_POINTS "$support" \
  OUTPUT_INDIVIDUAL_SUBCLOUDS OUT_CLOUD_DIR "$out/cc")
/usr/bin/python3 - "$stem" "$out/cc" "$load" "$total" "$eps" "$support" <<'EOF'
import glob, math, sys
import numpy as np
stem, folder, load, total, eps, support = sys.argv[1:7]
xyz = np.loadtxt(stem + ".xyz")
labels = np.loadtxt(stem + "_truth.txt", dtype=int)
key = lambda p: (round(p[0], 5), round(p[1], 5), round(p[2], 5))
index = {key(p): i for i, p in enumerate(xyz)}
planes = []
for f in sorted(glob.glob(folder + "/*PLANE*.asc")):
    pts = np.loadtxt(f, usecols=(0, 1, 2), ndmin=2)
    ids = [index.get(key(p), -1) for p in pts]
    c = pts.mean(axis=0)
    n = np.linalg.svd(pts - c, full_matrices=False)[2][2]
    if n[1] > 0:
        n = -n
    planes.append((n, -n.dot(c), ids))
ms = (float(total) - float(load)) * 1e3
print(f"{'CloudCompare -RANSAC (eps %s)' % eps:34s} {ms:8.1f} ms  planes {len(planes)}"
      f"  (whole command {float(total) * 1e3:.0f} ms, loading alone {float(load) * 1e3:.0f} ms)")
for name, y, label in (("floor", 1.1, 1), ("table", 0.35, 2)):
    best = None
    for n, d, ids in planes:
        angle = math.degrees(math.acos(min(1.0, -n[1])))
        gap = abs(d - y) + 0.01 * angle
        if angle < 10 and abs(d - y) < 0.1 and (best is None or gap < best[0]):
            best = (gap, n, d, ids)
    if best is None:
        print(f"    {name:6s} not found")
        continue
    _, n, d, ids = best
    real = int((labels == label).sum())
    tp = sum(1 for i in ids if i >= 0 and labels[i] == label)
    unmatched = sum(1 for i in ids if i < 0)
    print(f"    {name:6s} angle {math.degrees(math.acos(min(1.0, -n[1]))):.3f} deg  offset "
          f"{abs(d - y) * 1e3:.2f} mm  inliers {len(ids)}  precision {tp / len(ids):.4f}  "
          f"recall {tp / real:.4f}" + (f"  ({unmatched} unmatched)" if unmatched else ""))
EOF
