#!/bin/bash
# r47's comparisons (r47.sh) once its runs have been copied to docs/results/issue11/runs: r46w
# against r47w (wipe_pair_check.sh). Writes r47_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
"$here/wipe_pair_check.sh" "wipe, seeds 32-34 (r46w against r47w)" \
  r46w-wipe-regrip-by-indexing-confirm-s r47w-wipe-regrip-by-indexing-s 32 33 34 \
  > "$here/r47_check.txt"
cat "$here/r47_check.txt"
