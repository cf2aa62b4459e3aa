#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang, AddressSanitizer and UBSan into
# build-fuzz/ (or $DRC_FUZZ_BUILD_DIR) and runs each for $DRC_FUZZ_SECONDS (default 60).
# Exits non-zero on any finding. deploy/test.sh runs it after the other tests.
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=${DRC_FUZZ_BUILD_DIR:-build-fuzz}
seconds=${DRC_FUZZ_SECONDS:-60}
jobs=${DRC_JOBS:-$(nproc)}
sanitizers="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
generator=()
command -v ninja >/dev/null 2>&1 && [[ ! -f "$build_dir/CMakeCache.txt" ]] && generator=(-G Ninja)

# Everything in this build is instrumented (fuzzer-no-link: coverage for libFuzzer); the fuzzer
# binaries add the libFuzzer runtime themselves (tests/fuzz/CMakeLists.txt).
CC=clang CXX=clang++ cmake -S . -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="$sanitizers -fsanitize=fuzzer-no-link" \
  -DCMAKE_EXE_LINKER_FLAGS="$sanitizers" \
  -DDRC_BUILD_FUZZERS=ON -DDRC_BUILD_TESTS=ON -DDRC_BUILD_BENCHMARKS=OFF \
  -DDRC_FUZZ_SECONDS="$seconds" -UDRC_COMPONENTS -DDRC_DEBUG_INFO="${DRC_DEBUG_INFO:-full}"
cmake --build "$build_dir" -j "$jobs" --target drc_fuzzers
summary="$build_dir/tests/fuzz/fuzz-summary.txt"
rm -f "$summary"
status=0
ctest --test-dir "$build_dir" -L fuzz --output-on-failure || status=$?
cat "$summary" 2>/dev/null || true
exit "$status"
