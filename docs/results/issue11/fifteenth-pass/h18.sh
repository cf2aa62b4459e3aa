#!/bin/bash
# Fifteenth pass (written 2026-12-24 03:45 UTC, after w18 on seeds 1-3, before this run):
# the gripper frame on harvest, which the goal also asks for.
#   h18 (exploratory, seeds 1-3): t13's command (harvest, 5 demonstrations, all-successful, the
#   sample box) with --action-frame gripper; binaries /tmp/runbin20 (e80e541).
# Why: w18 (wipe, gripper frame) rose from 14/30 to 26/30 and reproduced 62 % of its takeovers'
# presses where the base frame reproduced 40 %; harvest's grasp is also a few-millimetre
# decision near an object (the jaws must close within the fruit's depth), which the base frame
# resolves as a small fraction of the workspace range.
# Hypotheses (pooled, McNemar exact on t13's 60 scenes): round 3 above round 0 (p < 0.05);
# round 3 above t13's round 3 (43/60) (p < 0.05); round 3 at least 0.8. Every run is reported.
B=/tmp/runbin20/experiment/drc-experiment
run() {  # name seed
  $B --build-dir /tmp/runbin20 --out /tmp/runs/$1-s$2 --seed $2 --task harvest --demonstrations 5 \
     --corrections all-successful --action-frame gripper --no-transfer --no-multi-arm \
     --no-ablation --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$2.out 2>&1
}
run h18-harvest-n5-all-successful-box-gripper 1 & run h18-harvest-n5-all-successful-box-gripper 2 &
run h18-harvest-n5-all-successful-box-gripper 3 & wait
touch /tmp/runs/h18.done
