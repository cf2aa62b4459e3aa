#!/bin/bash
# Eighteenth pass: does the intervention rate fall from round to round? drc-experiment
# --summarize's new test (every corrected episode's rate; Mann-Whitney of each round against the
# one before and Jonckheere-Terpstra over rounds 0-2, both by 20000 relabellings) on every seed
# set run with the main protocol (5 demonstrations, per-task corrections, gripper frame, blend 6),
# none left out, then on all of them pooled per task. Written after the rates had been read as
# means in earlier passes; the test is the same for every set.
#   harvest: h18 (1-3), h18c (4-6), p22h (10-12), m23h (13-15), m24 (16)
#   wipe:    w18 (1-3), w18c (4-6), w18d (7-9), p22w (10-12), m23w (13-15), m24 (16)
# Usage: trend_main_protocol.sh [DRC-EXPERIMENT] > trend_main_protocol.txt
B=${1:-build/experiment/drc-experiment}
R=/tmp/runs
H=(h18-harvest-n5-all-successful-box-gripper-s{1,2,3} h18c-harvest-n5-all-successful-box-gripper-s{4,5,6}
   p22h-harvest-n5-all-successful-box-gripper-s{10,11,12} m23h-harvest-defaults-s{13,14,15} m24-harvest-s16)
W=(w18-wipe-n5-absolute-box-gripper-s{1,2,3} w18c-wipe-n5-absolute-box-gripper-s{4,5,6}
   w18d-wipe-n5-absolute-box-gripper-s{7,8,9} p22w-wipe-n5-absolute-box-gripper-s{10,11,12}
   m23w-wipe-defaults-s{13,14,15} m24-wipe-s16)
show() {  # title run...
  local title=$1; shift
  local out=/tmp/trend-$$
  rm -rf $out
  $B --summarize "${@/#/$R/}" --out $out > /dev/null 2>&1 || { echo "$title: summarize failed"; return; }
  echo "### $title"
  grep -A4 '^| method | mean rate by round' $out/summary.md | grep -v '^|---' | grep -v '^| method'
  echo
  rm -rf $out
}
for set in "h18:0:3" "h18c:3:3" "p22h:6:3" "m23h:9:3" "m24 harvest:12:1"; do
  IFS=: read name from n <<< "$set"; show "harvest $name" "${H[@]:$from:$n}"
done
show "harvest, all 13 seeds" "${H[@]}"
for set in "w18:0:3" "w18c:3:3" "w18d:6:3" "p22w:9:3" "m23w:12:3" "m24 wipe:15:1"; do
  IFS=: read name from n <<< "$set"; show "wipe $name" "${W[@]:$from:$n}"
done
show "wipe, all 16 seeds" "${W[@]}"
