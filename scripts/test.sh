#!/usr/bin/env bash
# Installs the dependencies, builds, and runs every test.
#   scripts/test.sh             Release build, all tests (CTest)
#   scripts/test.sh --sanitize  the unit and CLI tests under ASan+UBSan (not the
#                               "slow" ones that run COLMAP for minutes: the
#                               Release run has them; under the sanitizers they
#                               take 3-20 minutes each)
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install_deps.sh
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
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" "${labels[@]}"
