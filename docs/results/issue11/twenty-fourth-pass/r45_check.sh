#!/bin/bash
# r45's hypotheses (r45.sh) once its runs have finished and been copied to docs/results/issue11/runs:
# I2, I3 and S from steps_check.py and forecast_check.py per seed set and pooled per task (round
# 0's evaluation the same scene by scene as the baseline's is the check that the round-0 policy
# repeated); I1 from drc-experiment --summarize (its rate table, pooled per task, new then
# baseline; binary DRC_EXPERIMENT, default /tmp/runbin45's); where the presses go
# (twin_presses.py, from the stores, by default in /tmp/runs). Writes r45_check.txt beside this
# script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
experiment=${DRC_EXPERIMENT:-/tmp/runbin45/experiment/drc-experiment}
h45() { for s in 1 2 3; do echo -n "$1/r45h-harvest-jaws-takeover-confirm-s$s "; done; }
h44() { for s in 1 2 3; do echo -n "$1/r44h-harvest-jaws-takeover-s$s "; done; }
d45() { for s in 26 27 28; do echo -n "$1/r45d-harvest-defaults-jaws-takeover-confirm-s$s "; done; }
d44() { for s in 26 27 28; do echo -n "$1/r44d-harvest-defaults-jaws-takeover-s$s "; done; }
w45() { for s in 1 2 3; do echo -n "$1/r45w-wipe-regrip-by-indexing-confirm-s$s "; done; }
w42() { for s in 1 2 3; do echo -n "$1/r42w-wipe-regrip-by-indexing-s$s "; done; }
# rates NAME RUN...: the DRC and absolute rate by round, pooled over the runs.
rates() {
  local name=$1
  shift
  echo "### $name"
  summary_of "$@" | rate_table
}
{
  compare_sets harvest \
    "seeds 1-3 (r45h against r44h)|$(h45 $R)|$(h44 $R)" \
    "seeds 26-28 (r45d against r44d)|$(d45 $R)|$(d44 $R)" \
    "harvest pooled over the six seeds|$(h45 $R) $(d45 $R)|$(h44 $R) $(d44 $R)"
  compare_sets wipe "wipe, seeds 1-3 (r45w against r42w)|$(w45 $R)|$(w42 $R)"
  echo "## the intervention rate by round"
  rates "harvest, r45 (six seeds)" $(h45 $R) $(d45 $R)
  rates "harvest, r44 (baseline)" $(h44 $R) $(d44 $R)
  rates "r45h" $(h45 $R)
  rates "r45d" $(d45 $R)
  rates "wipe, r45w" $(w45 $R)
  rates "wipe, r42w (baseline)" $(w42 $R)
  echo "## where the presses go (r45, then the baselines)"
  python3 "$here/twin_presses.py" harvest $(h45 $STORES) $(d45 $STORES)
  echo
  python3 "$here/twin_presses.py" harvest $(h44 $STORES) $(d44 $STORES)
  echo
  python3 "$here/twin_presses.py" wipe $(w45 $STORES)
  echo
  python3 "$here/twin_presses.py" wipe $(w42 $STORES)
} > "$here/r45_check.txt"
cat "$here/r45_check.txt"
