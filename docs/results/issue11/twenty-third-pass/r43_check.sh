#!/bin/bash
# r43's hypotheses (r43.sh) once its runs have finished and been copied to docs/results/issue11/runs:
# V1 and V2 (round 0) and V3 (rounds 0-2) from steps_check.py, success from forecast_check.py,
# per seed set and pooled over the six seeds; J (half-closed jaws held) and E (escalations) from
# the stores, by default in /tmp/runs. Writes r43_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
prev=$here/../twenty-second-pass
h43() { for s in 1 2 3; do echo -n "$1/r43h-harvest-jaws-patience-s$s "; done; }
h41() { for s in 1 2 3; do echo -n "$1/r41h-harvest-regrip-by-indexing-s$s "; done; }
d43() { for s in 26 27 28; do echo -n "$1/r43d-harvest-defaults-jaws-patience-s$s "; done; }
d41() { for s in 26 27 28; do echo -n "$1/r41d-harvest-defaults-regrip-by-indexing-s$s "; done; }
{
  compare_sets harvest \
    "seeds 1-3 (r43h against r41h)|$(h43 $R)|$(h41 $R)" \
    "seeds 26-28 (r43d against r41d)|$(d43 $R)|$(d41 $R)" \
    "pooled over the six seeds|$(h43 $R) $(d43 $R)|$(h41 $R) $(d41 $R)"
  echo "## J: half-closed jaws held in round 0 (r43, then r41)"
  python3 "$prev/half_closed_holds.py" $(h43 $STORES) $(d43 $STORES)
  python3 "$prev/half_closed_holds.py" $(h41 $STORES) $(d41 $STORES)
  echo
  echo "## E: round 0's escalated DRC corrections (r43, then r41)"
  python3 "$prev/escalations.py" $(h43 $STORES) $(d43 $STORES)
  python3 "$prev/escalations.py" $(h41 $STORES) $(d41 $STORES)
} > "$here/r43_check.txt"
cat "$here/r43_check.txt"
