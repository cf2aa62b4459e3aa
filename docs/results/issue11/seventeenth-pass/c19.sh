#!/bin/bash
# Seventeenth pass (written 2026-12-24 08:11 UTC, before any of these runs started). Binaries of
# 593e43a (/tmp/runbin22: fed15ee's, the binaries of t19 and w19, plus drc-experiment's 60 s wait
# for its arms), the same flags as sixteenth-pass/e19.sh (20 demonstrations,
# --corrections all-successful, the sample box, --action-frame gripper), seeds 4-6.
#
# Why: the check the sixteenth pass fixed before its runs. drc-experiment's default frame became
# gripper by e19's rule (t19 57/60 against t14's 52/60, w19 25/30 against w14's 23/30 on seeds
# 1-3); this repeats t19 and w19 on c14's seeds and scenes (c14 = the same protocol in the base
# frame, twelfth-pass/c14.sh).
#
#   c19h: harvest, seeds 4-6 (c14-harvest's 60 scenes).
#   c19w: wipe, seeds 4-6 (c14-wipe's 30 scenes).
# Decision rule, fixed in the sixteenth pass and unchanged: the default goes back to base if
# c19's round 3 loses more scenes than it gains against c14's round 3 (same scenes) on either
# task. Also read, pooled over seeds 4-6, McNemar exact on the paired scenes: round 3 >= 0.8 and
# above round 0 at p < 0.05 (issue 11's goal) on each task.
# A run that fails before its first episode is started again unchanged and reported; every run
# is reported.
B=/tmp/runbin22/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin22 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections all-successful --action-frame gripper --no-transfer \
     --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     > /tmp/runs/$1-s$4.out 2>&1
}
mkdir -p /tmp/runs
for s in 4 5 6; do
  run c19h-harvest-n20-all-successful-box-gripper harvest 20 $s &
  run c19w-wipe-n20-all-successful-box-gripper wipe 20 $s &
done
wait
touch /tmp/runs/c19.done
