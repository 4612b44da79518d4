#!/usr/bin/env bash
# Builds the benchmarks in Release (build-bench/) and runs every bench/*_bench executable,
# printing each one's table: meshprep's figure next to the peer's, measured in the same run.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${MESHPREP_BENCH_BUILD:-$root/build-bench}"
jobs="${JOBS:-2}"
MESHPREP_BENCH_DEPS=1 bash "$root/scripts/setup.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMESHPREP_BENCH=ON -DMESHPREP_TESTS=OFF >/dev/null
targets=()
for src in "$root"/bench/*_bench.cpp; do targets+=("$(basename "${src%.cpp}")"); done
ninja -C "$build" -j"$jobs" "${targets[@]}"
for t in "${targets[@]}"; do
  echo "== $t"
  "$build/bench/$t" "$@"
done
