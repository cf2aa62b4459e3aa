#!/bin/bash
# r50's hypotheses (r50.sh) once its runs have finished and been copied to docs/results/issue11/runs:
# I1 from drc-experiment --summarize's rate table and S from its success table and
# forecast_check.py's round 3 against round 0 (r50 has no baseline yet: forecast_check.py is
# given r50 for both, and only its "C1 new" line is kept); from the stores (default /tmp/runs):
# where the presses go (twin_presses.py) and how the twins grasp (twin_grasps.py). Writes
# r50_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
experiment=${DRC_EXPERIMENT:-/tmp/runbin49/experiment/drc-experiment}
replay=${REPLAY:-/tmp/runbin49/arm_agent/sim/drc-sim-replay}
d50() { for s in 38 39 40; do echo -n "$1/r50d-harvest-defaults-confirm-exclude-s$s "; done; }
{
  echo "## r50d (harvest seeds 38-40)"
  summary=$(summary_of $(d50 $R))
  rate_table <<< "$summary"
  success_table <<< "$summary"
  python3 "$forecast" harvest "$(d50 $R)" "$(d50 $R)" | grep "^C1 new"
  echo
  echo "## where the presses go"
  python3 "$here/../twenty-fourth-pass/twin_presses.py" harvest $(d50 $STORES)
  echo
  echo "## how the round's policy grasps alone (twins)"
  python3 "$here/twin_grasps.py" "$replay" $(d50 $STORES)
} > "$here/r50_check.txt"
cat "$here/r50_check.txt"
