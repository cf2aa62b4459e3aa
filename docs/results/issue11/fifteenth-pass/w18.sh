#!/bin/bash
# Fifteenth pass (written 2026-12-24 03:17 UTC, before the run and before its binaries existed;
# binaries of the commit that adds --action-frame, copied to /tmp/runbin20).
#
#   w18 (exploratory, seeds 1-3): w15's command (wipe, 5 demonstrations, the sample box,
#   --corrections absolute) with --action-frame gripper: every policy of the run, the pretrained
#   one included, predicts its target positions relative to the measured gripper.
#
# Why (measured after w17 and w15d, fourteenth-pass/press_fit.py and hover_states.py): round 3's
# wipe policy reproduces only 34-40 % of the presses in the takeovers it was trained on (the
# demonstrations' 72-87 %), its lead about 1.5 mm short of the taught one; where it hovers, its
# 10 nearest taught steps press in 35-45 % and their mean lead is below a press, and it ends at
# or below that average. In the base frame a 3 mm lead is 0.026 of the normalised range; relative
# to the gripper it is 0.29, so a press and an approach lie eleven times further apart for the
# denoiser to tell apart.
#
# Hypotheses (pooled over seeds 1-3; McNemar exact on the paired scenes, w15's 30 evaluation
# scenes): (1) round 3's policy reproduces a larger share of its takeovers' presses than w15's
# round 3 did (press_fit.py, pooled: above 0.40); (2) round 3 above round 0 (p < 0.05); (3)
# round 3 above w15's round 3 (13/30) (p < 0.05); (4) round 3 at least 0.8. Reported beside them:
# round 0 against w15's round 0 (the frame's effect on the pretrained policy), the intervention
# rates. Every run is reported; seeds 4-6 only if (3) holds.
B=/tmp/runbin20/experiment/drc-experiment
run() {  # name seed
  $B --build-dir /tmp/runbin20 --out /tmp/runs/$1-s$2 --seed $2 --task wipe --demonstrations 5 \
     --corrections absolute --action-frame gripper --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$2.out 2>&1
}
run w18-wipe-n5-absolute-box-gripper 1 & run w18-wipe-n5-absolute-box-gripper 2 &
run w18-wipe-n5-absolute-box-gripper 3 & wait
touch /tmp/runs/w18.done
