#!/usr/bin/env bash
# Installs every Debian package scanplan needs on a fresh Debian 12 machine.
# Idempotent: packages already installed are skipped; `apt-get update` runs only
# when something is missing. Needs root (or sudo).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # test and benchmark
  libgtest-dev libgmock-dev libbenchmark-dev
  # core libraries (see DESIGN.md "Chosen dependencies")
  libeigen3-dev libembree-dev libtbb-dev libassimp-dev libnanoflann-dev
  libcgal-dev libgmp-dev libmpfr-dev libboost-graph-dev libsqlite3-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libgeographiclib-dev libproj-dev proj-data libstb-dev libexiv2-dev
  # photogrammetry (CLI, CPU build)
  colmap
  # third-party readers used by tests of the exports
  gdal-bin libxml2-utils
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages already installed"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
echo "install_deps: installing ${missing[*]}"
"${sudo_cmd[@]}" apt-get update
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
