#!/bin/bash
# r46's hypotheses (r46.sh) once its runs have been copied to docs/results/issue11/runs: the
# success by round and the paired round 3 against round 0, and the intervention rate by round,
# from drc-experiment --summarize pooled over the three seeds (binary DRC_EXPERIMENT, default
# /tmp/runbin45's); where the presses go (twin_presses.py, from the stores, by default in
# /tmp/runs). Writes r46_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
experiment=${DRC_EXPERIMENT:-/tmp/runbin45/experiment/drc-experiment}
w46() { for s in 32 33 34; do echo -n "$1/r46w-wipe-regrip-by-indexing-confirm-s$s "; done; }
summary=$(summary_of $(w46 $R))
{
  echo "## r46w (wipe, seeds 32-34)"
  success_table <<< "$summary" | cut -d'|' -f1-4,7-9
  rate_table <<< "$summary"
  grep "^Paired exact test, round 3 against round 0" <<< "$summary"
  echo
  python3 "$here/twin_presses.py" wipe $(w46 $STORES)
} > "$here/r46_check.txt"
cat "$here/r46_check.txt"
