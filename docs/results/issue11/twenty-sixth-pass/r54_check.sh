#!/bin/bash
# r54's hypotheses (r54.sh) once its runs have been copied to docs/results/issue11/runs: operator
# steps rounds 0-2 and I4's rounds 1-2 sum scene by scene (steps_check.py) and successes
# (forecast_check.py) against r51d (without the choice; round 0's evaluation the same scene by
# scene is the check) and r50d (the exclusion); I1 from drc-experiment --summarize's rate table
# (binary DRC_EXPERIMENT, default /tmp/runbin53's); from the stores (default /tmp/runs) the
# trainer's relabelled-step counts and where the presses go. Writes r54_check.txt beside this
# script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
experiment=${DRC_EXPERIMENT:-/tmp/runbin53/experiment/drc-experiment}
d54() { for s in 38 39 40; do echo -n "$1/r54d-harvest-defaults-confirm-relabel-s$s "; done; }
d51() { for s in 38 39 40; do echo -n "$1/r51d-harvest-defaults-confirm-s$s "; done; }
d50() { for s in 38 39 40; do echo -n "$1/r50d-harvest-defaults-confirm-exclude-s$s "; done; }
{
  compare_rounds_sets harvest "$(d54 $R)" \
    "seeds 38-40, r54d against r51d (without the choice)|$(d51 $R)" \
    "seeds 38-40, r54d against r50d (the exclusion)|$(d50 $R)"
  echo "## full successes and the intervention rate by round (r54d)"
  summary_tables $(d54 $R)
  echo "## what the trainer relabelled (rounds 1-3's updates)"
  relabelled_counts $(d54 $STORES)
  echo
  echo "## where the presses go (r54d)"
  python3 "$here/../twenty-fourth-pass/twin_presses.py" harvest $(d54 $STORES)
} > "$here/r54_check.txt"
cat "$here/r54_check.txt"
