#!/usr/bin/env bash
# Configures and builds meshprep in build/ (Release). Extra CMake arguments are passed through.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B "${MESHPREP_BUILD_DIR:-build}" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "${MESHPREP_BUILD_DIR:-build}" -j "$(nproc)"
