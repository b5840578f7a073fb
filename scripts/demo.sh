#!/usr/bin/env bash
# The main job on the bundled default: installs the dependencies, builds, and
# runs the automatic scan loop (`scanplan scan`) on the castle scene:
#   survey (initial safe overhead flight) -> fly (exact clearance check
#   against the ground truth, photos rendered) -> recon (COLMAP with the
#   known poses, preview mesh) -> views -> plan -> fly -> ... until the
#   coverage target is met, coverage stops improving, or 3 iterations; then
#   the QGroundControl-like baseline with as many photos, and the report.
# Output goes to ./demo/ (or the folder given as the first argument); killed,
# the same command resumes where it stopped. It ends by printing where the
# report is.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install_deps.sh
./scripts/build.sh --target scanplan
bin=build/apps/scanplan/scanplan
out=${1:-demo}
mkdir -p "$out"

"$bin" --version
"$bin" scan --kind castle --out "$out"
"$bin" view "$out" --out "$out/view"
echo "demo: the report is $out/report.md (figures in $out/figures/, every iteration in $out/iter_NN/)"
echo "demo: the 3D view is $out/view/index.html (open it in a browser; no network needed)"
