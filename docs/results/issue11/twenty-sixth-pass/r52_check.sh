#!/bin/bash
# r52's hypotheses (r52.sh) once its runs have finished and been copied to docs/results/issue11/runs:
# I4 and S from steps_check.py (rounds 0-2 scene by scene) and forecast_check.py against r45h
# (round 0's evaluation the same scene by scene is the check that the rebuilt binaries
# reproduce) and against r49h (the exclusion); I1 from drc-experiment --summarize's rate table
# (binary DRC_EXPERIMENT, default /tmp/runbin52's); from the stores (default /tmp/runs): the
# trainer's relabelled-step counts, where the presses go (twin_presses.py), how the twins grasp
# (twin_grasps.py; REPLAY, default /tmp/runbin52's drc-sim-replay) and how round 3's
# evaluation failed (failures.py). Writes r52_check.txt (RUNS_OF=r53h: r53_check.txt) beside
# this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
experiment=${DRC_EXPERIMENT:-/tmp/runbin52/experiment/drc-experiment}
replay=${REPLAY:-/tmp/runbin52/arm_agent/sim/drc-sim-replay}
p25=$here/../twenty-fifth-pass
# RUNS_OF: the run name's prefix (r53h for r53, which r52's checks serve unchanged).
runs_of=${RUNS_OF:-r52h}
h52() { for s in 1 2 3; do echo -n "$1/$runs_of-harvest-confirm-relabel-s$s "; done; }
h49() { for s in 1 2 3; do echo -n "$1/r49h-harvest-confirm-exclude-s$s "; done; }
h45() { for s in 1 2 3; do echo -n "$1/r45h-harvest-jaws-takeover-confirm-s$s "; done; }
{
  # compare_rounds prints I4's own sum, rounds 1-2 (added after r53's results).
  compare_rounds_sets harvest "$(h52 $R)" \
    "seeds 1-3, $runs_of against r45h (without the choice)|$(h45 $R)" \
    "seeds 1-3, $runs_of against r49h (the exclusion)|$(h49 $R)"
  echo "## the intervention rate by round ($runs_of)"
  summary_of $(h52 $R) | rate_table
  echo "## what the trainer relabelled (each update's log line, rounds 0-2's updates)"
  relabelled_counts $(h52 $STORES)
  echo
  echo "## where the presses go ($runs_of)"
  python3 "$here/../twenty-fourth-pass/twin_presses.py" harvest $(h52 $STORES)
  echo
  echo "## how the round's policy grasps alone (twins; $runs_of)"
  python3 "$p25/twin_grasps.py" "$replay" $(h52 $STORES)
  echo
  echo "## how round 3's evaluation failed ($runs_of)"
  python3 "$p25/failures.py" harvest-r3-eval-raspberry $(h52 $STORES)
} > "$here/${runs_of%h}_check.txt"
cat "$here/${runs_of%h}_check.txt"
