#!/bin/bash
# r55's hypotheses (r55.sh) once its runs have been copied to docs/results/issue11/runs: operator
# steps rounds 0-2 and I4's rounds 1-2 sum scene by scene (steps_check.py) and successes
# (forecast_check.py) against r53h (N = 13; round 0's evaluation the same scene by scene is the
# check that the binaries reproduce) and r45h (neither choice); I1 from drc-experiment
# --summarize's rate table (binary DRC_EXPERIMENT, default /tmp/runbin53's); from the stores
# (default /tmp/runs): the trainer's relabelled-step counts, where the presses go
# (twin_presses.py), how the twins grasp (twin_grasps.py; REPLAY, default /tmp/runbin53's
# drc-sim-replay), how round 3's evaluation failed (failures.py) and the takeovers' leads
# against N = 35 (close_lead.py). Writes r55_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
experiment=${DRC_EXPERIMENT:-/tmp/runbin53/experiment/drc-experiment}
replay=${REPLAY:-/tmp/runbin53/arm_agent/sim/drc-sim-replay}
p25=$here/../twenty-fifth-pass
h55() { for s in 1 2 3; do echo -n "$1/r55h-harvest-confirm-relabel35-s$s "; done; }
h53() { for s in 1 2 3; do echo -n "$1/r53h-harvest-confirm-relabel-s$s "; done; }
h45() { for s in 1 2 3; do echo -n "$1/r45h-harvest-jaws-takeover-confirm-s$s "; done; }
{
  compare_rounds_sets harvest "$(h55 $R)" \
    "seeds 1-3, r55h against r53h (N = 13)|$(h53 $R)" \
    "seeds 1-3, r55h against r45h (neither choice)|$(h45 $R)"
  echo "## full successes and the intervention rate by round (r55h)"
  summary_tables $(h55 $R)
  echo "## what the trainer relabelled (rounds 1-3's updates)"
  relabelled_counts $(h55 $STORES)
  echo
  echo "## where the presses go (r55h)"
  python3 "$here/../twenty-fourth-pass/twin_presses.py" harvest $(h55 $STORES)
  echo
  echo "## how the round's policy grasps alone (twins; r55h)"
  python3 "$p25/twin_grasps.py" "$replay" $(h55 $STORES)
  echo
  echo "## how round 3's evaluation failed (r55h)"
  python3 "$p25/failures.py" harvest-r3-eval-raspberry $(h55 $STORES)
  echo
  echo "## the policy's shut commands before takeovers of them, against N = 35 (r55h)"
  python3 "$here/close_lead.py" 35 $(h55 $STORES)
} > "$here/r55_check.txt"
cat "$here/r55_check.txt"
