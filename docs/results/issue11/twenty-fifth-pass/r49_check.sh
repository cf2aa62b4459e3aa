#!/bin/bash
# r49's hypotheses (r49.sh) once its runs have finished and been copied to docs/results/issue11/runs:
# I4 and S from steps_check.py (rounds 0-2 scene by scene) and forecast_check.py, per seed set and
# pooled (round 0's evaluation the same scene by scene as r45's is the check that the binaries
# reproduce); I1 from drc-experiment --summarize's rate table (binary DRC_EXPERIMENT, default
# /tmp/runbin49's); from the stores (default /tmp/runs): where the presses go (twin_presses.py),
# how the twins grasp (twin_grasps.py; REPLAY, default /tmp/runbin49's drc-sim-replay) and how
# round 3's evaluation failed (failures.py, added after the results).
# Writes r49_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
experiment=${DRC_EXPERIMENT:-/tmp/runbin49/experiment/drc-experiment}
replay=${REPLAY:-/tmp/runbin49/arm_agent/sim/drc-sim-replay}
twins=$here/../twenty-fourth-pass/twin_presses.py
h49() { for s in 1 2 3; do echo -n "$1/r49h-harvest-confirm-exclude-s$s "; done; }
h45() { for s in 1 2 3; do echo -n "$1/r45h-harvest-jaws-takeover-confirm-s$s "; done; }
d49() { for s in 26 27 28; do echo -n "$1/r49d-harvest-defaults-confirm-exclude-s$s "; done; }
d45() { for s in 26 27 28; do echo -n "$1/r45d-harvest-defaults-jaws-takeover-confirm-s$s "; done; }
{
  for set in "seeds 1-3 (r49h against r45h)|$(h49 $R)|$(h45 $R)" \
             "seeds 26-28 (r49d against r45d)|$(d49 $R)|$(d45 $R)" \
             "harvest pooled over the six seeds|$(h49 $R) $(d49 $R)|$(h45 $R) $(d45 $R)"; do
    IFS='|' read -r name new base <<< "$set"
    echo "## $name"
    python3 "$steps" harvest "$new" "$base" 0,1,2
    python3 "$forecast" harvest "$new" "$base" | grep -v "^H1\|^H2" || true
    echo
  done
  echo "## the intervention rate by round"
  for set in "harvest, r49 (six seeds)|$(h49 $R) $(d49 $R)" \
             "harvest, r45 (baseline)|$(h45 $R) $(d45 $R)" \
             "r49h|$(h49 $R)" "r49d|$(d49 $R)"; do
    IFS='|' read -r name runs <<< "$set"
    echo "### $name"
    summary_of $runs | rate_table
  done
  echo "## where the presses go (r49, then r45)"
  python3 "$twins" harvest $(h49 $STORES) $(d49 $STORES)
  echo
  python3 "$twins" harvest $(h45 $STORES) $(d45 $STORES)
  echo
  echo "## how the round's policy grasps alone (twins; r49, then r45)"
  python3 "$here/twin_grasps.py" "$replay" $(h49 $STORES) $(d49 $STORES)
  python3 "$here/twin_grasps.py" "$replay" $(h45 $STORES) $(d45 $STORES)
  echo
  echo "## how round 3's evaluation failed (r49, then r45)"
  python3 "$here/failures.py" harvest-r3-eval-raspberry $(h49 $STORES) $(d49 $STORES)
  python3 "$here/failures.py" harvest-r3-eval-raspberry $(h45 $STORES) $(d45 $STORES)
} > "$here/r49_check.txt"
cat "$here/r49_check.txt"
