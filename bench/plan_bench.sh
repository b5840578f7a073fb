#!/usr/bin/env bash
# Flight planning, the thesis's method against the default, on the same
# scene and views (issue 6): tour length, mission length, mean leg length
# over the straight distance (A* legs against Lazy Theta*), flight time and
# planning time (printed by each plan line).
#
# Usage: bench/plan_bench.sh [DEMO_DIR] [WORK_DIR]
#   With DEMO_DIR (the output of scripts/demo.sh: recon/preview_mesh.ply and
#   recon/sparse) the views are those of the castle's preview mesh at 2 cm
#   GSD; without, the ground-truth castle at 5 cm with --target all (no
#   COLMAP needed). About a minute on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/apps/scanplan/scanplan
demo=${1:-}
work=${2:-/tmp/scanplan_plan_bench}
rm -rf "$work"
mkdir -p "$work"

if [ -n "$demo" ]; then
  mesh="$demo/recon/preview_mesh.ply"
  "$bin" views --mesh "$mesh" --model "$demo/recon/sparse" --roi rect:-32,-32,32,32 --gsd 0.02 \
    --home -40,-40,5 --out "$work/views.json"
else
  "$bin" scene --kind castle --seed 1 --out "$work/castle/castle.obj" > /dev/null
  mesh="$work/castle/castle.obj"
  "$bin" views --mesh "$mesh" --target all --camera sim640 --roi rect:-32,-32,32,32 --gsd 0.05 \
    --home -40,-40,5 --out "$work/views.json"
fi
for method in default thesis; do
  "$bin" plan --mesh "$mesh" --views "$work/views.json" --roi rect:-45,-45,45,45 \
    --method "$method" --out "$work/mission_$method.json"
done
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
s = {m: json.load(open(f"{work}/mission_{m}.json"))["metadata"]["summary"] for m in ("default", "thesis")}
d, t = s["default"], s["thesis"]
print(f"{'':24}{'default':>12}{'thesis':>12}{'ratio':>8}")
for key in ("tour_length_m", "length_m", "time_s", "mean_leg_ratio", "min_clearance_m"):
    print(f"{key:24}{d[key]:12.3f}{t[key]:12.3f}{d[key] / t[key]:8.3f}")
print(f"{'flown / views':24}{d['flown']:>8}/{d['views']:<3}{t['flown']:>8}/{t['views']:<3}")
print(f"{'flights':24}{d['flights']:12}{t['flights']:12}")
PY
