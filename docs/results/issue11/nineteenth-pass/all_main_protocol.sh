#!/bin/bash
# Every main-protocol run pooled, from the committed results.json (docs/results/issue11/runs):
# harvest seeds 1-6 and 10-19 (16 runs), wipe seeds 1-19 (19 runs); the sets as
# eighteenth-pass/trend_main_protocol.sh grouped them, with r32 (seeds 17-19) added.
# Usage: all_main_protocol.sh [drc-experiment] > all_main_protocol.txt
# Later runs are added by name (directories under runs/) in EXTRA_HARVEST and EXTRA_WIPE.
B=${1:-build/experiment/drc-experiment}
R=docs/results/issue11/runs
H=(h18-harvest-n5-all-successful-box-gripper-s{1,2,3} h18c-harvest-n5-all-successful-box-gripper-s{4,5,6}
   p22h-harvest-n5-all-successful-box-gripper-s{10,11,12} m23h-harvest-defaults-s{13,14,15} m24-harvest-s16
   r32h-harvest-defaults-s{17,18,19} $EXTRA_HARVEST)
W=(w18-wipe-n5-absolute-box-gripper-s{1,2,3} w18c-wipe-n5-absolute-box-gripper-s{4,5,6}
   w18d-wipe-n5-absolute-box-gripper-s{7,8,9} p22w-wipe-n5-absolute-box-gripper-s{10,11,12}
   m23w-wipe-defaults-s{13,14,15} m24-wipe-s16 r32w-wipe-defaults-s{17,18,19} $EXTRA_WIPE)
for task in harvest wipe; do
  if [ $task = harvest ]; then runs=("${H[@]}"); else runs=("${W[@]}"); fi
  out=/tmp/all-main-$task-$$
  rm -rf $out
  $B --summarize "${runs[@]/#/$R/}" --out $out > /dev/null 2>&1 || { echo "$task: summarize failed"; continue; }
  echo "### $task, ${#runs[@]} runs"
  grep -A6 '^| round | runs | full successes' $out/summary.md
  grep -E '^Paired exact' $out/summary.md
  echo
  grep -A4 '^| method | mean rate by round' $out/summary.md
  echo
  rm -rf $out
done
