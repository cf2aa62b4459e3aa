#!/bin/bash
# r42's hypotheses (r42.sh) once its runs have finished and been copied to docs/results/issue11/runs
# (X1-X3 harvest against r41h, W1-W2 wipe against r30w); X2's exclusion reads the stores, by
# default in /tmp/runs. Writes r42_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
h42() { for s in 1 2 3; do echo -n "$1/r42h-harvest-regrip-by-indexing-counts-policy-motion-s$s "; done; }
h41() { for s in 1 2 3; do echo -n "$1/r41h-harvest-regrip-by-indexing-s$s "; done; }
w42() { for s in 1 2 3; do echo -n "$1/r42w-wipe-regrip-by-indexing-s$s "; done; }
w30="$R/r30w-wipe-n5-absolute-box-gripper-s1 $R/r30w-wipe-n5-absolute-box-gripper-s2 $R/r30w-wipe-n5-absolute-box-gripper-s3"
{
  compare_sets harvest \
    "harvest, seeds 1-3: r42h (indexing + drc-counts-policy-motion) against r41h (indexing)|$(h42 $R)|$(h41 $R)" |
    sed '$d'
  python3 "$here/half_closed_holds.py" $(h42 $STORES)
  echo
  compare_sets wipe "wipe, seeds 1-3: r42w (indexing) against r30w|$(w42 $R)|$w30" | sed '$d'
} > "$here/r42_check.txt"
cat "$here/r42_check.txt"
