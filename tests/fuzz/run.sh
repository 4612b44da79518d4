#!/usr/bin/env bash
# Builds the reader and job-parser fuzzers with clang (build-fuzz/, ASan+UBSan+libFuzzer) and runs each for
# SECONDS (default 20) from the committed seeds. Crashes are written to build-fuzz/fuzz-artifacts/.
# Usage: tests/fuzz/run.sh [SECONDS] [format ...]   (targets: stl obj ply off gz job nrrd)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
seconds="${1:-20}"
shift || true
formats=("$@")
[ ${#formats[@]} -eq 0 ] && formats=(stl obj ply off gz job nrrd)
build="${MESHPREP_FUZZ_BUILD:-$root/build-fuzz}"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DMESHPREP_FUZZ=ON -DMESHPREP_TESTS=ON >/dev/null
targets=()
for f in "${formats[@]}"; do targets+=("fuzz_$f"); done
ninja -C "$build" -j"${JOBS:-2}" "${targets[@]}"
mkdir -p "$build/fuzz-artifacts"
status=0
for f in "${formats[@]}"; do
  work="$build/fuzz-corpus/$f"   # grows as the fuzzer finds new inputs; seeds stay untouched
  mkdir -p "$work"
  echo "== fuzz_$f for ${seconds}s"
  "$build/tests/fuzz/fuzz_$f" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$build/fuzz-artifacts/${f}-" \
    "$work" "$root/tests/fuzz/corpus/$f" || status=1
done
exit $status
