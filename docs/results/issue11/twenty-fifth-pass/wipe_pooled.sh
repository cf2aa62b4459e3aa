#!/bin/bash
# Wipe's intervention rate by round pooled over the three seed sets run with the twenty-fourth
# pass's --expert confirm-failing-s=1.0 (r45w seeds 1-3, r46w 32-34, r48c 35-37; every such run,
# none left out), then without it on the same seeds (r42w 1-3, r47w 32-34,
# r48b 35-37). Descriptive, not a hypothesis fixed before those runs (the issue asks for three
# seeds). Binary DRC_EXPERIMENT, default /tmp/runbin49's. Writes wipe_pooled.txt beside this.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
experiment=${DRC_EXPERIMENT:-/tmp/runbin49/experiment/drc-experiment}
{
  echo "### wipe with confirm-failing-s=1.0: r45w, r46w, r48c (nine seeds)"
  summary_of $R/r45w-wipe-regrip-by-indexing-confirm-s{1,2,3} \
             $R/r46w-wipe-regrip-by-indexing-confirm-s{32,33,34} \
             $R/r48c-wipe-regrip-by-indexing-confirm-s{35,36,37} | rate_table
  echo "### wipe without it on the same seeds: r42w, r47w, r48b (nine seeds)"
  summary_of $R/r42w-wipe-regrip-by-indexing-s{1,2,3} $R/r47w-wipe-regrip-by-indexing-s{32,33,34} \
             $R/r48b-wipe-regrip-by-indexing-s{35,36,37} | rate_table
} > "$here/wipe_pooled.txt"
cat "$here/wipe_pooled.txt"
