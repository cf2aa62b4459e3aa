#!/bin/bash
# r50 against its baseline r51 (r51.sh) once both have been copied to docs/results/issue11/runs:
# operator steps rounds 0-2 scene by scene (steps_check.py) and successes (forecast_check.py;
# round 0's evaluation the same scene by scene is the check), both runs' rates by round
# (binary DRC_EXPERIMENT, default /tmp/runbin49's), and the presses on scenes the twin solves
# (twin_presses.py, stores default /tmp/runs). Writes r51_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
experiment=${DRC_EXPERIMENT:-/tmp/runbin49/experiment/drc-experiment}
d50() { for s in 38 39 40; do echo -n "$1/r50d-harvest-defaults-confirm-exclude-s$s "; done; }
d51() { for s in 38 39 40; do echo -n "$1/r51d-harvest-defaults-confirm-s$s "; done; }
{
  echo "## seeds 38-40 (r50d against r51d)"
  python3 "$steps" harvest "$(d50 $R)" "$(d51 $R)" 0,1,2
  python3 "$forecast" harvest "$(d50 $R)" "$(d51 $R)" | grep -v "^H1\|^H2" || true
  echo
  echo "## the intervention rate by round (r51d)"
  summary_of $(d51 $R) | rate_table
  echo "## where the presses go (r51d)"
  python3 "$here/../twenty-fourth-pass/twin_presses.py" harvest $(d51 $STORES)
} > "$here/r51_check.txt"
cat "$here/r51_check.txt"
