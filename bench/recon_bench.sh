#!/usr/bin/env bash
# Time per reconstruction step (features, matching, triangulation or mapping,
# preview mesh) for 40 and 80 simulated photos of the block scene at
# 640 x 480, with geometry-chosen pairs against exhaustive matching.
# Prints one line per run from report.json. Takes about 15 minutes on 2 cores
# (exhaustive matching of 80 photos alone is about 7).
# Usage: bench/recon_bench.sh [WORK_DIR]   (default /tmp/scanplan_recon_bench)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/apps/scanplan/scanplan
work=${1:-/tmp/scanplan_recon_bench}
rm -rf "$work"
mkdir -p "$work"

"$bin" scene --kind block --seed 1 --out "$work/block.obj" > /dev/null
# 40 photos: 80 % / 60 % overlap; 80 photos: 89 % / 68 %.
plan() {  # name front side
  "$bin" survey --roi rect:-15,-13,14,13 --altitude 28 --camera sim640 --front-overlap "$2" \
    --side-overlap "$3" --margin 0.25 --home -18,-18,2 --out "$work/$1.json" > /dev/null
  "$bin" fly --scene "$work/block.obj" --mission "$work/$1.json" --out "$work/$1" > /dev/null 2>&1
  echo "$1: $(ls "$work/$1/images" | wc -l) photos"
}
plan n40 0.8 0.6
plan n80 0.89 0.68

for set in n40 n80; do
  for mode in "known-poses" "sfm"; do
    for matching in pairs exhaustive; do
      out="$work/$set-$mode-$matching"
      extra=()
      # SfM reuses the known-poses run's database: its features and matches
      # are the same, so its line times the mapper and alignment alone.
      if [ "$mode" = "sfm" ]; then
        extra=(--sfm --database "$work/$set-known-poses-$matching/database.db")
      fi
      "$bin" recon --images "$work/$set/images" --poses "$work/$set/sparse" "${extra[@]}" \
        --matching "$matching" --truth-mesh "$work/block.obj" --out "$out" > /dev/null 2>&1
      python3 - "$out/report.json" "$set" "$mode" "$matching" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
s = r["seconds"]
steps = " ".join(f"{k} {v:.1f}s" for k, v in s.items())
err = r.get("camera_center_error_m") or {}
print(f"{sys.argv[2]} {sys.argv[3]:11s} {sys.argv[4]:10s} registered {r['images']['registered']}/{r['images']['total']}"
      f" pairs {r['pairs']['matched_now']} points {r['points']['count']}"
      f" reproj {r['points']['mean_reprojection_error_px']:.2f}px"
      f" centre-err-median {err.get('median', 0):.4f}m | {steps} | total {r['total_seconds']:.1f}s")
PY
    done
  done
done
