#!/bin/bash
# r47's comparisons (r47.sh) once its runs have been copied to docs/results/issue11/runs: r46w
# against r47w on the same scenes (steps_check.py, forecast_check.py), both runs' success and
# intervention rate by round (drc-experiment --summarize; binary DRC_EXPERIMENT, default
# /tmp/runbin45's), where r47w's presses go (twin_presses.py, stores by default in /tmp/runs).
# Writes r47_check.txt beside this script.
set -e
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../check_lib.sh"
experiment=${DRC_EXPERIMENT:-/tmp/runbin45/experiment/drc-experiment}
w46() { for s in 32 33 34; do echo -n "$1/r46w-wipe-regrip-by-indexing-confirm-s$s "; done; }
w47() { for s in 32 33 34; do echo -n "$1/r47w-wipe-regrip-by-indexing-s$s "; done; }
{
  compare_sets wipe "wipe, seeds 32-34 (r46w against r47w)|$(w46 $R)|$(w47 $R)"
  for runs in w46 w47; do
    out=$(mktemp -d)
    "$experiment" --summarize $($runs "$R") --out "$out" > /dev/null
    echo "### r${runs:1}w"
    sed -n '/^| round | full successes/,/^$/p' "$out/summary.md" | cut -d'|' -f1-4
    sed -n '/^| method | mean rate by round/,/^$/p' "$out/summary.md"
    rm -rf "$out"
  done
  python3 "$here/twin_presses.py" wipe $(w47 $STORES)
} > "$here/r47_check.txt"
cat "$here/r47_check.txt"
