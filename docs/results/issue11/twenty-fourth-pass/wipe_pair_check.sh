#!/bin/bash
# wipe_pair_check.sh TITLE NEW BASELINE SEED...: a wipe run with the confirmation (NEW, run names
# up to the seed, e.g. r46w-wipe-regrip-by-indexing-confirm-s) against one without it
# (BASELINE) on the same seeds, from the committed runs in docs/results/issue11/runs: both on
# the same scenes (steps_check.py, forecast_check.py), each one's success and intervention rate
# by round (drc-experiment --summarize; binary DRC_EXPERIMENT, default /tmp/runbin45's), and
# where each one's presses go (twin_presses.py, stores by default in /tmp/runs). Prints to
# stdout.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
experiment=${DRC_EXPERIMENT:-/tmp/runbin45/experiment/drc-experiment}
title=$1 new=$2 base=$3
shift 3
seeds="$*"
runs() { for s in $seeds; do echo -n "$1/$2$s "; done; }
compare_sets wipe "$title|$(runs $R $new)|$(runs $R $base)"
for prefix in "$new" "$base"; do
  summary=$(summary_of $(runs $R $prefix))
  echo "### ${prefix%%-*}"
  success_table <<< "$summary" | cut -d'|' -f1-4
  rate_table <<< "$summary"
done
python3 "$here/twin_presses.py" wipe $(runs $STORES $new)
echo
python3 "$here/twin_presses.py" wipe $(runs $STORES $base)
