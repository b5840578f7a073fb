#!/usr/bin/env bash
# Installs every Debian package scanplan needs on a fresh Debian 12 machine.
# Idempotent: packages already installed are skipped; `apt-get update` runs only
# when something is missing. Needs root (or sudo).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # the sanitizer and fuzzing build (scripts/build.sh --sanitize, scripts/fuzz.sh);
  # CI's format check (scripts/check_format.sh)
  clang-14 libclang-rt-14-dev libomp-14-dev clang-format
  # test and benchmark
  libgtest-dev libgmock-dev libbenchmark-dev
  # core libraries (see DESIGN.md "Chosen dependencies")
  libeigen3-dev libembree-dev libtbb-dev libassimp-dev libnanoflann-dev
  libcgal-dev libgmp-dev libmpfr-dev libboost-graph-dev libsqlite3-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libgeographiclib-dev libproj-dev proj-data libstb-dev libexiv2-dev libminizip-dev
  # photogrammetry (CLI, CPU build)
  colmap
  # third-party readers used by tests of the exports (and node for the npm ones)
  gdal-bin libxml2-utils unzip nodejs
  # the viewer page's test (headless)
  chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Debian's nodejs comes without npm (the npm package); NodeSource's bundles it.
if ! command -v npm >/dev/null 2>&1; then missing+=(npm); fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages already installed"
else
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  echo "install_deps: installing ${missing[*]}"
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi

# The npm packages of the viewer page (viewer: three.js, esbuild) and of the
# export tests' third-party readers (tests/js), at the versions their
# package-lock.json pins; reinstalled only when a lock changes.
for js in viewer tests/js; do
  stamp=$js/node_modules/.scanplan-installed-lock.json
  if ! cmp -s "$js/package-lock.json" "$stamp" 2>/dev/null; then
    echo "install_deps: npm ci in $js"
    npm ci --prefix "$js" --no-audit --no-fund
    cp "$js/package-lock.json" "$stamp"
  fi
done
