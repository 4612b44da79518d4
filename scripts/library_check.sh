#!/usr/bin/env bash
# Checks meshprep as an installed library: builds it without the service (-DMESHPREP_SERVICE=OFF,
# so CLI11, cpp-httplib and SQLite are not needed) in build-lib/, installs it into a temporary
# prefix, compiles every installed header on its own against that prefix (the installed set must
# be self-contained), then builds examples/library with find_package(meshprep) and runs it on
# examples/bracket.stl, which must print the normal deviation's p95.
# MESHPREP_LIB_BUILD_DIR overrides build-lib/; MESHPREP_LIB_PREFIX keeps the prefix (else a temp dir).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=${MESHPREP_LIB_BUILD_DIR:-build-lib}
jobs=${MESHPREP_JOBS:-$(nproc)}
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=${MESHPREP_LIB_PREFIX:-$work/prefix}

echo "== configure and build the libraries ($build)"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMESHPREP_SERVICE=OFF -DMESHPREP_TESTS=OFF \
  -DMESHPREP_WERROR=ON "${launcher[@]}" >/dev/null
cmake --build "$build" -j "$jobs"
cmake --install "$build" --prefix "$prefix" >/dev/null
echo "installed into $prefix"

echo "== every installed header compiles on its own"
# A throwaway project whose one object library holds a one-line .cpp per header, linked to
# meshprep::config and meshprep::pipeline (the whole installed set) from the prefix.
headers_root=$prefix/include/meshprep
mkdir -p "$work/headers/src"
count=0
while IFS= read -r header; do
  rel=${header#"$headers_root"/}
  echo "#include \"$rel\"" >"$work/headers/src/$(echo "$rel" | tr '/.' '__').cpp"
  count=$((count + 1))
done < <(find "$headers_root" -name '*.h' | sort)
cat >"$work/headers/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.22)
project(meshprep_header_check LANGUAGES CXX)
find_package(meshprep REQUIRED)
file(GLOB _src ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(header_check OBJECT ${_src})
target_link_libraries(header_check PRIVATE meshprep::config meshprep::pipeline meshprep::io)
target_compile_options(header_check PRIVATE -Wall -Wextra -Wshadow -pedantic -Werror)
EOF
cmake -S "$work/headers" -B "$work/headers/build" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}" >/dev/null
cmake --build "$work/headers/build" -j "$jobs" >/dev/null
echo "$count headers compile standalone"

echo "== examples/library against the prefix"
cmake -S examples/library -B "$work/example" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
  "${launcher[@]}" >/dev/null
cmake --build "$work/example" -j "$jobs" >/dev/null
out=$("$work/example/remesh_report" "$root/examples/bracket.stl" "$work/bracket_remeshed.stl")
echo "$out"
if ! [[ $out =~ ^normal_deviation_p95_deg\ [0-9.eE+-]+$ ]] || ! [[ -s $work/bracket_remeshed.stl ]]; then
  echo "library_check: the example did not print a p95 or write its mesh" >&2
  exit 1
fi
echo "library_check: ok"
