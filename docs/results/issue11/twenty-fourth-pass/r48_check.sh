#!/bin/bash
# r48's hypotheses (r48.sh) once its runs have been copied to docs/results/issue11/runs: r48c
# against r48b (wipe_pair_check.sh). Writes r48_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
"$here/wipe_pair_check.sh" "wipe, seeds 35-37 (r48c against r48b)" \
  r48c-wipe-regrip-by-indexing-confirm-s r48b-wipe-regrip-by-indexing-s 35 36 37 \
  > "$here/r48_check.txt"
cat "$here/r48_check.txt"
