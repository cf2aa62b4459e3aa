#!/bin/bash
# Twenty-first pass (written 2026-12-24 20:39 UTC, before its runs). Binaries /tmp/runbin39
# (00fe6f6). Exploratory: an operator-model parameter found after seeing results (r38d's stores:
# escalated absolute presses in harvest's retreat and place re-grip every 4-5 steps and never
# let go until the place phase ends, because a re-grip restarts the settle clock and the handle's
# range (0.45 s at full hand speed) runs out before settle_s (0.5 s)). No default changes
# whatever it shows.
#   r39h: r30h's command (seeds 1-3, harvest) with --expert regrip-keeps-settle=true;
#   r39w: r30w's command (seeds 1-3, wipe) with the same.
# The parameter acts only at a re-grip of a correction that looked done, never in a teleop
# demonstration, so the demonstrations, round 0's policy and its evaluation and uncorrected
# episodes are r30h's and r30w's (checked); round 0's corrected episodes are paired exactly.
# Hypotheses (against the committed r30h, r30w):
#   S1 harvest round-0 DRC operator steps fewer than r30h's: fewer on more scenes than more,
#      sign test p < 0.05 (forecast_check.py);
#   S2 harvest round-0 DRC / absolute operator steps below r30h's 2.79;
#   S3 harvest DRC / absolute operator steps over rounds 0-2 below r30h's 2.82.
#   Also reported: the same for wipe, absolute's steps, success and the DRC rate.
# A run that fails before its first episode is started again unchanged.
B=/tmp/runbin39/experiment/drc-experiment
run() {  # name task corrections seed
  $B --build-dir /tmp/runbin39 --out /tmp/runs/$1-s$4 --seed $4 --task $2 --demonstrations 5 \
     --corrections $3 --action-frame gripper --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 --expert regrip-keeps-settle=true \
     > /tmp/runs/$1-s$4.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do
  run r39h-harvest-regrip-keeps-settle harvest all-successful $s &
  run r39w-wipe-regrip-keeps-settle wipe absolute $s &
done
wait
touch /tmp/runs/r39.done
