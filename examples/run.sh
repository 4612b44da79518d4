#!/usr/bin/env bash
# Sets up (Debian packages), builds, and runs the bundled example job: cleaning a CAD-style
# bracket export (slivers, a repeated face, a collapsed face) into a closed mesh with a report.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh -DMESHPREP_TESTS=OFF
./build/service/meshprep run examples/bracket_clean.json
echo "mesh:   examples/out/bracket_clean.stl"
echo "report: examples/out/bracket_clean.report.json (and .report.html)"
