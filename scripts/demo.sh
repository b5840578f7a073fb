#!/usr/bin/env bash
# The main job on the bundled default: installs the dependencies, builds, and
# runs the most complete pipeline scanplan has so far on the castle scene:
#   scene (ground truth) -> survey (initial safe overhead flight) ->
#   fly (exact clearance check against the ground truth, photos rendered at
#   every capture point, true poses as a COLMAP model) -> recon (COLMAP on
#   the photos with the known poses: sparse model, preview mesh, known free
#   space, errors against the ground truth) -> info.
# It becomes the full automatic scan loop (`scanplan scan`) as that lands.
# Output goes to ./demo/ (or the folder given as the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install_deps.sh
./scripts/build.sh --target scanplan
bin=build/apps/scanplan/scanplan
out=${1:-demo}
mkdir -p "$out"

"$bin" --version
"$bin" scene --kind castle --seed 1 --out "$out/castle/castle.obj"
"$bin" survey --roi rect:-32,-32,32,32 --altitude 40 --camera sim640 \
  --front-overlap 0.75 --side-overlap 0.6 --home -40,-40,2 --out "$out/survey.json"
"$bin" fly --scene "$out/castle/castle.obj" --mission "$out/survey.json" --out "$out/flight"
"$bin" recon --images "$out/flight/images" --poses "$out/flight/sparse" \
  --truth-mesh "$out/castle/castle.obj" --out "$out/recon"
"$bin" info "$out/recon/sparse"
echo "demo: photos in $out/flight/images, true poses in $out/flight/sparse," \
     "clearance report in $out/flight/flight_report.json; reconstruction in $out/recon" \
     "(sparse/, preview_mesh.ply, free_space.ply, report.json)"
