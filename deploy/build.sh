#!/usr/bin/env bash
# Configures and builds drc into build/ (or $DRC_BUILD_DIR). Extra arguments go to CMake.
# Used by deploy/test.sh and deploy/demo.sh; safe to run again (incremental).
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=${DRC_BUILD_DIR:-build}
jobs=${DRC_JOBS:-$(nproc)}
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
if [[ -f "$build_dir/CMakeCache.txt" ]] && ! grep -q "CMAKE_GENERATOR:INTERNAL=${generator[1]:-Unix Makefiles}" "$build_dir/CMakeCache.txt"; then
  generator=()  # keep whatever generator the existing build dir was made with
fi

cmake -S . -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@"
cmake --build "$build_dir" -j "$jobs"
