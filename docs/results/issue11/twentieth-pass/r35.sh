#!/bin/bash
# Twentieth pass (written 2026-12-24 17:37 UTC, before its runs). Baseline binaries
# /tmp/runbin34base (da9dcc5: the main protocol as every results run since the seventeenth pass
# ran it; nothing changed). Seeds never run by any pass on these tasks.
#
# More independent checks of the main protocol as drc-experiment runs it by default (r32's
# command), started beside r34's second half so the cores are used (at most six runs at once):
#   r35h: harvest, seeds 23-25; then r35w: wipe, seeds 20-22.
# (r34b is the same check on harvest, seeds 20-22.)
# Hypotheses, each reported whatever it shows (pooled over each set of three seeds):
#   C1 round 3 >= 0.8 and above round 0 by McNemar exact p < 0.05;
#   C2 the DRC intervention rate falls over rounds 0-2 (Jonckheere-Terpstra p < 0.05).
# With every earlier main-protocol run they give the spread of round 3 over seed sets.
# A run that fails before its first episode is started again unchanged.
B=/tmp/runbin34base/experiment/drc-experiment
run() {  # name task seed
  $B --build-dir /tmp/runbin34base --out /tmp/runs/$1-s$3 --seed $3 --task $2 --no-transfer \
     --no-multi-arm --no-ablation > /tmp/runs/$1-s$3.out 2>&1
}
mkdir -p /tmp/runs
for s in 23 24 25; do run r35h-harvest-defaults harvest $s & done
wait
for s in 20 21 22; do run r35w-wipe-defaults wipe $s & done
wait
touch /tmp/runs/r35.done
