#!/bin/bash
# r44's hypotheses (r44.sh) once its runs have finished and been copied to docs/results/issue11/runs:
# T1-T3 from steps_check.py (round 0's absolute steps against r43's: equal on every scene is the
# check that absolute repeated), success from forecast_check.py, per seed set and pooled over the
# six seeds; round 0's DRC corrections by kind from the stores (corrections_split.py), by default
# in /tmp/runs. Writes r44_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
h44() { for s in 1 2 3; do echo -n "$1/r44h-harvest-jaws-takeover-s$s "; done; }
h43() { for s in 1 2 3; do echo -n "$1/r43h-harvest-jaws-patience-s$s "; done; }
d44() { for s in 26 27 28; do echo -n "$1/r44d-harvest-defaults-jaws-takeover-s$s "; done; }
d43() { for s in 26 27 28; do echo -n "$1/r43d-harvest-defaults-jaws-patience-s$s "; done; }
{
  compare_sets harvest \
    "seeds 1-3 (r44h against r43h)|$(h44 $R)|$(h43 $R)" \
    "seeds 26-28 (r44d against r43d)|$(d44 $R)|$(d43 $R)" \
    "pooled over the six seeds|$(h44 $R) $(d44 $R)|$(h43 $R) $(d43 $R)"
  echo "## round 0's DRC corrections by kind (r44, then r43)"
  python3 "$here/corrections_split.py" $(h44 $STORES) $(d44 $STORES)
  python3 "$here/corrections_split.py" $(h43 $STORES) $(d43 $STORES)
} > "$here/r44_check.txt"
cat "$here/r44_check.txt"
