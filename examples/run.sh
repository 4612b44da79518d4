#!/usr/bin/env bash
# Sets up (Debian packages), builds, and runs the bundled example jobs. The main one: a filleted
# CAD part through clean -> features -> resample_blends -> remesh with its report; the same part
# defeatured and remeshed (profile replacement "sharp": its fillets and corners become the sharp box). Then cleaning
# a CAD-style bracket export (slivers, a repeated face, a collapsed face) into a closed mesh, and
# a milled block (CSG: a box minus a ball-end and a flat-end tool path and a drilled hole)
# extracted with sharp edges by Extended Marching Cubes.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh -DMESHPREP_TESTS=OFF
./build/service/meshprep run examples/filleted_block.json
./build/service/meshprep run examples/filleted_block_sharp.json
./build/service/meshprep run examples/bracket_clean.json
./build/service/meshprep run examples/milling.json
echo "meshes:  examples/out/filleted_block.stl, examples/out/filleted_block_sharp.stl, examples/out/bracket_clean.stl, examples/out/milling.stl"
echo "reports: examples/out/filleted_block.report.json, examples/out/filleted_block_sharp.report.json, examples/out/bracket_clean.report.json, examples/out/milling.report.json (and .report.html, with the mesh in 3D)"
echo "ParaView: examples/out/filleted_block.vtp (the output mesh with its per-face quality arrays)"
