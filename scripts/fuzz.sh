#!/usr/bin/env bash
# Runs every libFuzzer harness of fuzz/ for SECONDS_PER_TARGET (default 30),
# as many at a time as there are cores, then fails if any found a crash, a
# hang (over 10 s on one input), a sanitizer report or an allocation over
# 2 GiB.
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   e.g. scripts/fuzz.sh 600 tsplib
# Builds build-asan/ (scripts/build.sh --sanitize) first. Seeds: fuzz/seeds/,
# fuzz/regressions/ (every input that once failed), the project's test data
# and ../shared/data. Working corpora grow in build-asan/fuzz/corpus/; what a
# fuzzer finds lands in build-asan/fuzz/findings/TARGET/ with its log, and its
# report and input (Base64) are printed.
# SCANPLAN_FUZZ_SEED: libFuzzer's -seed (0, the default, is a random one);
# with CI=true it is 1, so the same commit meets the same inputs each run.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-30}
shift || true
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "fuzz.sh: SECONDS_PER_TARGET must be a whole number >= 1, not '$seconds'" >&2
  exit 1
fi
fuzz_seed=${SCANPLAN_FUZZ_SEED:-0}
if [ "${CI:-}" = true ] && [ -z "${SCANPLAN_FUZZ_SEED:-}" ]; then fuzz_seed=1; fi
if ! [[ "$fuzz_seed" =~ ^[0-9]+$ ]]; then
  echo "fuzz.sh: SCANPLAN_FUZZ_SEED must be a whole number, not '$fuzz_seed'" >&2
  exit 1
fi
shared=${SCANPLAN_SHARED_DATA_DIR:-../shared/data}
if [ ! -d "$shared" ]; then
  echo "fuzz.sh: no shared data at $shared (set SCANPLAN_SHARED_DATA_DIR): the seeds need it" >&2
  exit 1
fi

./scripts/build.sh --sanitize --target fuzzers >/dev/null
out=build-asan/fuzz
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in fuzz/fuzz_*.cc; do
    name=$(basename "$f" .cc)
    [ "$name" = fuzz_input ] || targets+=("${name#fuzz_}")
  done
fi

# Seeds outside fuzz/seeds: joined into one input where a harness reads several files.
sep=$'\n--8<--\n'
seed() {  # seed TARGET NAME: stdin becomes the seed's content
  mkdir -p "$out/corpus/$1"
  cat >"$out/corpus/$1/seed-$2"
}
join_files() {  # the files, separated as fuzz_input.h's SplitParts expects
  local first=1
  for f in "$@"; do
    if [ $first -eq 0 ]; then printf '%s' "$sep"; fi
    cat "$f"
    first=0
  done
}
for t in "${targets[@]}"; do mkdir -p "$out/corpus/$t" "$out/findings/$t"; done
join_files tests/data/sample/box_textured.obj tests/data/sample/box_textured.mtl | seed mesh_obj box
for d in tests/data/colmap/txt tests/data/colmap/handwritten tests/data/sample/model; do
  join_files "$d/cameras.txt" "$d/images.txt" "$d/points3D.txt" | seed colmap_text "$(basename "$d")"
done
join_files tests/data/colmap/bin/cameras.bin tests/data/colmap/bin/images.bin \
  tests/data/colmap/bin/points3D.bin | seed colmap_binary bin
for f in "$shared"/tsplib/*.tsp "$shared"/tsplib/*.tour; do
  seed tsplib "$(basename "$f")" <"$f"
done
for f in "$shared"/movingai/*.3dmap; do
  { printf '\0'; head -c 60000 "$f"; } | seed movingai "$(basename "$f")"
done
for f in "$shared"/movingai/*.3dscen; do
  { printf '\1'; head -c 60000 "$f"; } | seed movingai "$(basename "$f")"
done
for f in $(ls "$shared"/drone/brighton_beach/images/*.JPG | head -3); do
  head -c 65536 "$f" | seed exif "$(basename "$f")"  # the EXIF lies in the first segments
done
printf '\2PINHOLE,640,480,554.3,554.3,320,240' | seed cli_values camera
printf '\2phantom3' | seed cli_values preset
printf '\0rect:0,0,100,80' | seed cli_values roi_rect
printf '\000%s' '0,0;100,0;100,30;30,30' | seed cli_values roi
printf '\1{"type":"Polygon","coordinates":[[[0,0],[40,0],[40,30],[0,0]]]}' | seed cli_values geojson
printf '\1# ring\n0 0\n40,0\n40 30\n' | seed cli_values roi_text
printf '\3%s' '1.5,-2,30' | seed cli_values vector
printf '\4%s' '-90,-10' | seed cli_values range
printf '\5%s' '50.82,-0.14,12' | seed cli_values origin

run_one() {
  local t=$1 seeds=()
  for d in "fuzz/seeds/$t" "fuzz/regressions/$t"; do
    if [ -d "$d" ]; then seeds+=("$d"); fi
  done
  # -rss_limit_mb: an allocation the input asks for beyond 2 GiB is a finding
  # (readers bound their sizes first); -timeout: 10 s on one input is a hang.
  "build-asan/fuzz/fuzz_$t" -max_total_time="$seconds" -seed="$fuzz_seed" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$out/findings/$t/" \
    "$out/corpus/$t" "${seeds[@]}" >"$out/findings/$t/log.txt" 2>&1
}
export -f run_one
export out seconds fuzz_seed
# The harnesses' files (fuzz_input.h) stay inside the build folder.
export TMPDIR="$PWD/$out/tmp"
rm -rf "$TMPDIR"
mkdir -p "$TMPDIR"
# Leaks inside third-party code, each with its reason (the tests' list).
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan_suppressions.txt:print_suppressions=0"
start=$(date +%s)
status=0
printf '%s\n' "${targets[@]}" | xargs -P "$(nproc)" -I{} bash -c 'run_one {}' || status=1
echo "fuzz.sh: ${#targets[@]} targets, $seconds s each, seed $fuzz_seed, $(($(date +%s) - start)) s in all"
printf '%-18s %12s %8s %s\n' target executions corpus result
for t in "${targets[@]}"; do
  log=$out/findings/$t/log.txt
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  result=ok
  if ls "$out/findings/$t" | grep -qv '^log.txt$'; then
    result="FOUND: $(ls "$out/findings/$t" | grep -v '^log.txt$' | head -3 | tr '\n' ' ')(see $log)"
    status=1
  elif ! grep -q 'Done [0-9]* runs' "$log"; then
    result="did not finish (see $log)"
    status=1
  fi
  printf '%-18s %12s %8s %s\n' "$t" "$runs" "$(ls "$out/corpus/$t" | wc -l)" "$result"
done
# What was found, so that a CI log alone reproduces it: the report from its
# first error line and the input in Base64.
for t in "${targets[@]}"; do
  log=$out/findings/$t/log.txt
  if ls "$out/findings/$t" | grep -qv '^log.txt$'; then
    echo "=== fuzz.sh: $t: the finding's report and input"
    sed -n '/==ERROR\|^==[0-9]*== *ERROR\|runtime error\|ALARM\|out-of-memory\|DEADLYSIGNAL/,$p' "$log" |
      grep -v '^#[0-9]' | head -60
    grep '^Base64:' "$log" || true
  fi
done
exit $status
