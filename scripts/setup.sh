#!/usr/bin/env bash
# Installs meshprep's build and test dependencies from Debian 12 packages (idempotent: apt runs
# only when something is missing). Needs root or sudo.
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build pkg-config git python3
  libopenmesh-dev libembree-dev libtbb-dev nlohmann-json3-dev libspdlog-dev libgtest-dev
  libeigen3-dev libcli11-dev zlib1g-dev libcpp-httplib-dev libsqlite3-dev
  libjs-three
)
# libjs-three: three.js, inlined into the HTML report's 3D view when a report is written.
# Test-only extras: clang for the fuzzers, OpenFOAM's surfaceCheck as the external judge, the
# peer library the benchmarks compare against, Chromium for the dashboard and 3D-view checks,
# VTK's Python reader (python3-vtk9, what ParaView is built on) for the .vtp check, and a
# one-node Slurm (slurm-wlm, munge) for the cluster test.
if [[ "${MESHPREP_TEST_DEPS:-0}" == 1 ]]; then
  PACKAGES+=(clang libclang-rt-14-dev openfoam libmeshoptimizer-dev chromium python3-vtk9 slurm-wlm munge)
fi
# Benchmark extras (bench/run.sh): the peers measured side by side.
if [[ "${MESHPREP_BENCH_DEPS:-0}" == 1 ]]; then
  PACKAGES+=(libmeshoptimizer-dev libcgal-dev libopenvdb-dev libboost-iostreams-dev)
fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [[ $(id -u) -eq 0 ]] || SUDO="sudo"
  echo "meshprep setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
