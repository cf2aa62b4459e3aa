#!/usr/bin/env bash
# The main job: installs the dependencies (when root), builds drc and runs what exists end to end.
#
# Today that is the correction core: its tests and its control-step benchmark. The full
# experiment (server, simulated arms, simulated expert, trainer; issue 7) replaces this once its
# components have landed, and this script will say so.
set -euo pipefail
cd "$(dirname "$0")/.."

if [[ $(id -u) -eq 0 ]]; then
  deploy/install-deps.sh
fi
deploy/build.sh -UDRC_COMPONENTS
build_dir=${DRC_BUILD_DIR:-build}

echo
echo "== drc demo: what exists end to end today is the correction core (core/) =="
echo "   The multi-process experiment is not built yet; see the README's status section."
echo
"$build_dir/core/core_test" --gtest_brief=1
"$build_dir/bench/core/core_bench" --benchmark_min_time=0.2
