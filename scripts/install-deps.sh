#!/usr/bin/env bash
# Installs the Debian packages partrans needs, only those that are missing.
# Run as root (or with sudo available). Safe to run repeatedly.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  clang-format           # make format-check (docs/contributing.md)
  libvtk9-dev            # VTK readers and writers (.vti, .vtr, .vtp)
  libtomlplusplus-dev    # case files
  libcli11-dev           # command line
  libfmt-dev             # formatting
  libeigen3-dev          # small dense solves (the mls reconstruction's moment systems)
  libmuparser-dev        # concentration expressions in case files
  nlohmann-json3-dev     # partrans inspect --json
  libfftw3-dev           # cosine transforms of the velocity projection (partrans_projection)
  libnetcdf-dev          # NetCDF (CF) velocity fields: reader and writer (partrans_io)
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-matplotlib python3-numpy python3-vtk9   # example pictures (/usr/bin/python3)
  python3-scipy python3-pysph   # jet comparison (examples/04) and the benchmarks' peers (bench/peers/)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
