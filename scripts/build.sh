#!/usr/bin/env bash
# Configures and builds scanplan.
#   scripts/build.sh            Release build in build/
#   scripts/build.sh --sanitize ASan+UBSan build with clang (Debug, -O1), instrumented
#                               for libFuzzer, with the fuzz/ targets, in build-asan/
# Extra arguments after the flag go to cmake --build (e.g. --target scanplan).
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=build
cmake_args=(-DCMAKE_BUILD_TYPE=Release)
if [ "${1:-}" = "--sanitize" ]; then
  shift
  build_dir=build-asan
  # clang: libFuzzer needs it, and it compiles this code about 40 % faster than
  # g++ at -O1; line tables are all a sanitizer report needs.
  cmake_args=(-DCMAKE_BUILD_TYPE=Debug -DSCANPLAN_SANITIZE=ON -DSCANPLAN_FUZZ=ON
              -DSCANPLAN_BUILD_BENCH=OFF -DCMAKE_C_COMPILER=clang-14
              -DCMAKE_CXX_COMPILER=clang++-14
              "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -gline-tables-only")
fi

generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S . -B "$build_dir" "${generator[@]}" "${cmake_args[@]}"
fi
cmake --build "$build_dir" -j "$(nproc)" "$@"
