#!/usr/bin/env bash
# Installs the dependencies (when run as root), builds everything and runs every test.
# Exits non-zero when any test fails. This is the command the README and CI use.
set -euo pipefail
cd "$(dirname "$0")/.."

# Each phase's wall time, printed as it ends and again at the end (where CI's time goes).
timings=()
phase_started=$SECONDS
phase_done() {
  timings+=("$1 $((SECONDS - phase_started)) s")
  echo "test.sh: $1 took $((SECONDS - phase_started)) s"
  phase_started=$SECONDS
}
trap 'printf "test.sh: %s\n" "${timings[@]}"' EXIT

if [[ $(id -u) -eq 0 ]]; then
  deploy/install-deps.sh
else
  echo "test.sh: not root, skipping deploy/install-deps.sh (run it once as root on a new machine)"
fi
phase_done install

# -U drops a narrowed DRC_COMPONENTS from an old cache: every component is built and tested.
# DRC_DEBUG_INFO=lines (what CI sets) compiles line tables only: faster, same code.
deploy/build.sh -DDRC_BUILD_TESTS=ON -UDRC_COMPONENTS -DDRC_DEBUG_INFO="${DRC_DEBUG_INFO:-full}"
phase_done build

build_dir=${DRC_BUILD_DIR:-build}
# Unit tests are independent and fast: two at a time. The cross-component tests start several
# processes each and run one at a time by default (the machine has two cores). Both sets run
# before a failure stops the script.
status=0
ctest --test-dir "$build_dir" --output-on-failure --timeout 600 -L unit -j "${DRC_UNIT_TEST_JOBS:-2}" ||
  status=$?
phase_done "unit tests"
ctest --test-dir "$build_dir" --output-on-failure --timeout 600 -LE unit -j "${DRC_TEST_JOBS:-1}" ||
  status=$?
phase_done "integration and e2e tests"
[[ $status -eq 0 ]] || exit "$status"

# The lock annotations (ABSL_GUARDED_BY and friends on absl::Mutex), checked by clang's
# -Wthread-safety over every file that uses them.
deploy/thread_safety.sh
phase_done "thread-safety analysis"

# The libFuzzer targets in a clang build of their own (build-fuzz/): the server's decoders and
# validation layer, and the arm's safety limits under any input (tests/fuzz).
DRC_FUZZ_SECONDS=${DRC_FUZZ_SECONDS:-30} deploy/fuzz.sh
phase_done "fuzzing (build and run)"
