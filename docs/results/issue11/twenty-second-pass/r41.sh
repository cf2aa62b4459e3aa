#!/bin/bash
# Twenty-second pass (written 2026-12-24 23:01 UTC, before its runs). Binaries /tmp/runbin41 (e4acccf).
# A first start at 22:55 with 260624a's binaries was stopped at 23:00, in round 0's
# pretraining, before any result: a new e2e test showed the expert's re-grip by the button
# never sent the hand's motion of the sample that reached the end of the range (fixed in
# e4acccf); its outputs are in /tmp/runs/aborted and are not used.
# Exploratory: the indexing clutch (OperatorInput.indexing) built after measuring r40d's stores
# (1581 of round 0's 2506 drc operator steps came after re-grips of the handle in the approach:
# every re-grip let go of the pedal, which handed an absolute correction's arm back to the
# policy for clutch_s, and the policy pulled it back about as far as the hand had moved it).
# The expert uses the button with --expert regrip-by-indexing=true (drc and absolute only). No
# default changes whatever it shows.
#   r41h: r39h's command (seeds 1-3, harvest; r30h's protocol) with regrip-by-indexing instead
#         of regrip-keeps-settle; baseline the committed r30h.
#   r41d: r38d's command (drc-experiment's defaults, harvest, seeds 26-28) with
#         regrip-by-indexing; baseline the committed r38d.
# The parameter never acts in teleop, so the demonstrations, round 0's policy, its evaluation and
# uncorrected episodes are the baselines' (to be checked); round 0's corrected episodes are
# paired exactly, scene by scene.
# Hypotheses:
#   V1 round-0 DRC operator steps fewer than the baseline's: fewer on more scenes than more,
#      sign test p < 0.05, pooled over the six seeds (also given per seed set);
#   V2 round-0 DRC operator steps fewer than absolute's on the same scenes (the paper: ~0.7):
#      DRC / absolute below 1 pooled over the six seeds and DRC fewer on more scenes than more,
#      sign test p < 0.05;
#   V3 DRC / absolute operator steps over rounds 0-2 below 1 and below the baseline's.
#   Also reported: absolute's steps against the baseline's, success of rounds 0-3 with Wilson
#   intervals, round 3 against round 0 and against the baseline's round 3 (McNemar, paired
#   scenes), the DRC rate by round.
# A run that fails before its first episode is started again unchanged.
B=/tmp/runbin41/experiment/drc-experiment
mkdir -p /tmp/runs
for s in 1 2 3; do
  $B --build-dir /tmp/runbin41 --out /tmp/runs/r41h-harvest-regrip-by-indexing-s$s --seed $s \
     --task harvest --demonstrations 5 --corrections all-successful --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     --expert regrip-by-indexing=true > /tmp/runs/r41h-harvest-regrip-by-indexing-s$s.out 2>&1 &
done
for s in 26 27 28; do
  $B --build-dir /tmp/runbin41 --out /tmp/runs/r41d-harvest-defaults-regrip-by-indexing-s$s \
     --seed $s --task harvest --no-transfer --no-multi-arm --no-ablation \
     --expert regrip-by-indexing=true > /tmp/runs/r41d-harvest-defaults-regrip-by-indexing-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r41.done
