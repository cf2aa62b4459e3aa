#!/bin/bash
# r41's hypotheses (r41.sh) once its runs have finished and been copied to docs/results/issue11/runs:
# V1 and V2 (round 0) and V3 (rounds 0-2) from steps_check.py, success from forecast_check.py,
# per seed set and pooled over the six seeds. Writes r41_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
new13="$R/r41h-harvest-regrip-by-indexing-s1 $R/r41h-harvest-regrip-by-indexing-s2 $R/r41h-harvest-regrip-by-indexing-s3"
base13="$R/r30h-harvest-n5-all-successful-box-gripper-s1 $R/r30h-harvest-n5-all-successful-box-gripper-s2 $R/r30h-harvest-n5-all-successful-box-gripper-s3"
new26="$R/r41d-harvest-defaults-regrip-by-indexing-s26 $R/r41d-harvest-defaults-regrip-by-indexing-s27 $R/r41d-harvest-defaults-regrip-by-indexing-s28"
base26="$R/r38d-harvest-defaults-s26 $R/r38d-harvest-defaults-s27 $R/r38d-harvest-defaults-s28"
compare_sets harvest "seeds 1-3 (r41h against r30h)|$new13|$base13" \
  "seeds 26-28 (r41d against r38d)|$new26|$base26" \
  "pooled over the six seeds|$new13 $new26|$base13 $base26" > "$here/r41_check.txt"
cat "$here/r41_check.txt"
