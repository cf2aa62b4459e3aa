#!/bin/bash
# Twentieth pass (written 2026-12-24 17:42 UTC, before its runs; a first version committed at
# 17:40, never started, ran h18's command in the base frame: replaced before any run by this one,
# which keeps round 0's policy the same as r30h's and so compares exactly). Baseline binaries
# /tmp/runbin34base (da9dcc5). Exploratory: a control for a mechanism, not a protocol change.
#
# Measured before it (twin_deviation.py, twin_overshoot.py on r30h and r31h, nothing changed):
# over the first 3 s of each first DRC press in harvest, the arm's deviation from its
# uncorrected twin along the offset reaches a median 2.81x the offset (seeds 1-3; 2.49x on
# 13-15; 65 of 72 presses above 1.5x), and DRC first grasp presses overshoot in 55 of 60
# episodes where the twin over the same steps overshoots in 12 (McNemar 43 / 0, p = 2.3e-13).
# An offset that only shifted the targets would give 1x. The eighteenth pass found why it might
# be more (policy_sensitivity 0.93: a gripper-frame policy follows its own pose, so with
# drc-arm's --policy-pose measured each new chunk starts from the arm already shifted and the
# offset is added again) and that showing the policy its uncorrected pose (u25h) did not make
# round 0's DRC corrections cheaper (4165 -> 3903 steps, p = 0.71); it had no stores of the
# steps. This run repeats u25h's command exactly (h18's with --policy-pose uncorrected; expected
# to reproduce u25h's results scene by scene, lockstep clock) to have them.
#   r36h: harvest, seeds 1-3.
# Hypotheses (round 0, where the policy is r30h's: the same pretrained policy on the same scenes):
#   A1 twin_deviation.py: pooled median <= 1.5 and at most half of the presses above 1.5
#      (r30h: 2.81, 65 / 72) -- the uncorrected pose removes the re-added offset;
#   A2 twin_overshoot.py: DRC first grasp presses overshooting fewer than r30h's 17 / 21 in
#      round 0 (Fisher exact p < 0.05).
# If A1 holds and, as in u25h, the DRC steps do not fall, the re-added offset is not what DRC's
# steps are spent on; if A1 fails, the deviation has another cause. No default changes.
B=/tmp/runbin34base/experiment/drc-experiment
run() {  # name seed
  $B --build-dir /tmp/runbin34base --out /tmp/runs/$1-s$2 --seed $2 --task harvest \
     --demonstrations 5 --corrections all-successful --action-frame gripper --chunk-blend-steps 6 \
     --trainer-threads 2 --policy-pose uncorrected --no-transfer --no-multi-arm --no-ablation \
     > /tmp/runs/$1-s$2.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do run r36h-harvest-uncorrected-pose $s & done
wait
touch /tmp/runs/r36.done
