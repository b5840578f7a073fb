#!/usr/bin/env bash
# Installs the dependencies, builds, and runs every test.
#   scripts/test.sh             Release build, all tests (CTest)
#   scripts/test.sh --sanitize  clang ASan+UBSan build: the unit and CLI tests
#                               (not the "slow" ones that run COLMAP or the
#                               CLI hundreds of times: the Release run has
#                               them; under the sanitizers they take 3-20
#                               minutes each)
# A test that was skipped or not run fails the run. With CI=true a missing
# COLMAP, ../shared/data or chromium fails it first, each named: a green CI
# means every test ran.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install_deps.sh
if [ "${CI:-}" = true ]; then
  shared=${SCANPLAN_SHARED_DATA_DIR:-../shared/data}
  missing=()
  command -v "${SCANPLAN_COLMAP:-colmap}" >/dev/null 2>&1 || missing+=("COLMAP (${SCANPLAN_COLMAP:-colmap} is not on PATH)")
  [ -d "$shared" ] || missing+=("the real test data ($shared is not a folder)")
  command -v chromium >/dev/null 2>&1 || missing+=("chromium (the viewer page's test)")
  if [ ${#missing[@]} -gt 0 ]; then
    printf 'test.sh: CI=true needs every test to run, but this machine lacks:\n' >&2
    printf '  - %s\n' "${missing[@]}" >&2
    exit 1
  fi
fi
build_dir=build
if [ "${1:-}" = "--sanitize" ]; then
  build_dir=build-asan
  ./scripts/build.sh --sanitize
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan_suppressions.txt:print_suppressions=0"
else
  ./scripts/build.sh
fi
labels=()
if [ "$build_dir" = build-asan ]; then labels=(-LE slow); fi
log=$build_dir/Testing/test.log
mkdir -p "$build_dir/Testing"
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" "${labels[@]}" | tee "$log"
# No test here skips on purpose: a skip is a fixture that failed (gtest
# reports a failed SetUpTestSuite as skipped tests, which CTest counts as
# passed) or a missing tool; either way the run fails, CI or not.
if grep -Eq '\*\*\*Skipped|\*\*\*Not Run' "$log"; then
  echo "test.sh: some tests were skipped or not run:" >&2
  grep -E '\*\*\*Skipped|\*\*\*Not Run' "$log" >&2
  exit 1
fi
