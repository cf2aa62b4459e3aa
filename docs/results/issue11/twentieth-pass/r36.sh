#!/bin/bash
# Twentieth pass (written 2026-12-24 17:40 UTC, before its runs). Baseline binaries
# /tmp/runbin34base (da9dcc5). Exploratory: a control for a mechanism, not a protocol change.
#
# Measured before it (twin_deviation.py, twin_overshoot.py on r30h and r31h, nothing changed):
# over the first 3 s of each first DRC press in harvest, the arm's deviation from its
# uncorrected twin along the offset reaches a median 2.81x the offset (seeds 1-3; 2.49x on
# 13-15; 65 of 72 presses above 1.5x), and DRC first grasp presses overshoot in 55 of 60
# episodes where the twin over the same steps overshoots in 12 (McNemar 43 / 0, p = 2.3e-13).
# An offset that only shifted the targets would give 1x. Reading: the policy's targets are
# predicted relative to the gripper (--action-frame gripper, the main protocol since the
# sixteenth pass), so each new chunk starts from the arm already shifted by the offset and the
# offset is added on top again: the shift is taken in once per re-plan, not once.
# Test: h18's command (as r30h) with the targets in the arm's base frame, where a chunk does not
# start from the measured gripper. Seeds 1-3, harvest.
#   r36h: --action-frame base.
# Hypotheses:
#   A1 twin_deviation.py pooled median <= 1.5 and at most half of the presses above 1.5
#      (gripper frame: 2.81, 65 / 72);
#   A2 twin_overshoot.py: DRC first grasp presses overshooting fewer than r30h's 55 / 60
#      (Fisher exact p < 0.05).
#   Also reported: DRC / absolute operator steps, success by round (t13, the base frame before
#   the chunk cross-fade and box, is the nearest earlier run).
# Exploratory: whatever it shows, no default changes in this pass.
B=/tmp/runbin34base/experiment/drc-experiment
run() {  # name seed
  $B --build-dir /tmp/runbin34base --out /tmp/runs/$1-s$2 --seed $2 --task harvest \
     --demonstrations 5 --corrections all-successful --action-frame base --chunk-blend-steps 6 \
     --trainer-threads 2 --no-transfer --no-multi-arm --no-ablation > /tmp/runs/$1-s$2.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do run r36h-harvest-n5-all-successful-box-base $s & done
wait
touch /tmp/runs/r36.done
