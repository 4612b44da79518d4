#!/usr/bin/env bash
# The test command: installs dependencies, builds with warnings as errors, runs the whole suite
# with ctest (unit, bad-input, real-data and surfaceCheck integration tests; real-data tests
# skip when ../shared/data/meshes is absent), then the installed-library check
# (scripts/library_check.sh) and a short fuzz run of every reader and the job parser.
# MESHPREP_FUZZ_SECONDS=0 skips fuzzing.
set -euo pipefail
cd "$(dirname "$0")/.."
MESHPREP_TEST_DEPS=1 bash scripts/setup.sh
MESHPREP_BUILD_DIR=build bash scripts/build.sh -DMESHPREP_WERROR=ON -DMESHPREP_TESTS=ON
ctest --test-dir build --output-on-failure -j "$(nproc)"
bash scripts/library_check.sh  # the libraries alone: install, headers standalone, examples/library
if [[ "${MESHPREP_FUZZ_SECONDS:-10}" != 0 && -x tests/fuzz/run.sh ]]; then
  bash tests/fuzz/run.sh "${MESHPREP_FUZZ_SECONDS:-10}"
fi
