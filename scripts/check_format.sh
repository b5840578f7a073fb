#!/usr/bin/env bash
# Checks that every C++ source and header git tracks is as clang-format
# (.clang-format) writes it; exit 1 naming each file that is not, with the
# command that fixes them. Run by .ci/run; clang-format comes from
# scripts/install_deps.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || {
  echo "check_format: clang-format not found; run scripts/install_deps.sh" >&2
  exit 1
}
mapfile -t files < <(git ls-files '*.cc' '*.h')
if ! report=$(clang-format --dry-run -Werror "${files[@]}" 2>&1); then
  mapfile -t bad < <(printf '%s\n' "$report" | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error: .*/\1/p' | sort -u)
  [ ${#bad[@]} -gt 0 ] || { printf '%s\n' "$report" >&2; exit 1; }  # clang-format itself failed
  printf 'check_format: not clang-formatted: %s\n' "${bad[@]}" >&2
  echo "check_format: fix with: clang-format -i ${bad[*]}" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files as clang-format writes them"
