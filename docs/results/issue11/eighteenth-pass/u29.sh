#!/bin/bash
# Eighteenth pass (written 2026-12-24 13:23 UTC, after u28's results, before its runs). Binaries
# of bc40c26 (/tmp/runbin28). Exploratory check of u28 on other seeds: m23's command (the main
# protocol by drc-experiment's defaults, seeds 13-15) with `--expert handle-range-m=0.15` added
# and nothing else. The demonstrations use the same handle, so the policies differ from m23's:
# the comparison is on the same scenes.
#   u29h: harvest, seeds 13-15.   u29w: wipe, seeds 13-15.
# Hypotheses (pooled over seeds 13-15, against m23 on the same scenes):
#   L1 harvest round 0: the share of DRC pedal steps in churning chains (regrip_chains.py) below
#      m23h's 77 %.
#   L2 harvest round 0: DRC / absolute operator steps below 1.5 (m23h 2.90; u28h 1.10).
#   L3 on each task round 3 not below m23's by McNemar exact p < 0.05.
# Rule: exploratory; no default changes on it. Reported whatever it shows (if the session ends
# before it finishes, the next one reports it). A run that fails before its first episode is
# started again unchanged.
B=/tmp/runbin28/experiment/drc-experiment
run() {  # name task seed
  $B --build-dir /tmp/runbin28 --out /tmp/runs/$1-s$3 --seed $3 --task $2 --no-transfer \
     --no-multi-arm --no-ablation --expert handle-range-m=0.15 > /tmp/runs/$1-s$3.out 2>&1
}
mkdir -p /tmp/runs
for s in 13 14 15; do
  run u29h-harvest-range150 harvest $s &
  run u29w-wipe-range150 wipe $s &
done
wait
touch /tmp/runs/u29.done
