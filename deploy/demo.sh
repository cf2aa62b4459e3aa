#!/usr/bin/env bash
# The main job: installs the dependencies (when root), builds drc and runs the paper's experiment
# end to end — drc-server, drc-policy, three simulated drc-arm per task and drc-console's
# simulated expert on 127.0.0.1 — leaving results.json, report.md and plots in out/experiment.
#
#   deploy/demo.sh                 the full protocol (both tasks, three rounds, transfer, 3 arms)
#   deploy/demo.sh --quick         the reduced protocol CI runs (a few minutes)
#   deploy/demo.sh --seed 2 ...    any drc-experiment flag (see --help)
set -euo pipefail
cd "$(dirname "$0")/.."

if [[ $(id -u) -eq 0 ]]; then
  deploy/install-deps.sh
fi
deploy/build.sh -UDRC_COMPONENTS
build_dir=${DRC_BUILD_DIR:-build}

out=out/experiment
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  [[ ${args[i]} == --out ]] && out=${args[i + 1]}
done
[[ " $* " == *" --out "* ]] || set -- --out "$out" "$@"
"$build_dir/experiment/drc-experiment" "$@"
echo
echo "report: $out/report.md   numbers: $out/results.json   plots: $out/*.png"
