#!/bin/bash
# Sixteenth pass (written 2026-12-24 04:56 UTC, before any of these runs started). Binaries of
# fed15ee (/tmp/runbin21; behaviourally e80e541's, the fifteenth pass's, plus drc-experiment's
# 60 s wait for its servers), drc-experiment's default protocol (20 demonstrations,
# --corrections all-successful, the sample box) with --action-frame gripper.
#
# Why: in the fifteenth pass the gripper frame raised round 3 above the base frame's on the same
# scenes from 5 demonstrations on every seed set it ran (wipe 1-3, 4-6, 7-9; harvest 1-3 by 7
# scenes, p = 0.19). Whether it becomes drc-experiment's default frame is decided on the
# default protocol, which these runs measure:
#
#   t19: harvest, 20 demonstrations, seeds 1-3 (t14's 60 scenes, base frame).
#   w19: wipe, 20 demonstrations, seeds 1-3 (w14's 30 scenes, base frame).
#   h18c (niced, so that it takes what t19 and w19 leave): h18 (harvest from 5, all-successful,
#        gripper) on seeds 4-6, c10's scenes (base frame, no box), the check h18 did not earn by
#        its own rule; run for its own sake, reported whatever it shows.
#   c19 (t19 and w19 on seeds 4-6) is for the next session, whatever these show.
# Hypotheses, pooled over three seeds, McNemar exact on the paired scenes:
#   (1) on each task round 3 >= 0.8 and above round 0 (p < 0.05), issue 11's goal. From a round 0
#       of 0.7-0.8 in the base frame the test needs ~8 more scenes gained than lost; failing it
#       is the likely outcome, and a stronger gripper-frame round 0 would make it likelier.
#   (2) on each task round 3 in the gripper frame is not below the base frame's (gained >= lost).
# Decision rule, fixed now: drc-experiment's default frame becomes gripper if (2) holds on both
# tasks here; c19 then checks it on seeds 4-6 and the default goes back to base if c19's round 3
# loses more scenes than it gains against c14 on either task.
# A run that fails before its first episode is started again unchanged and reported; every run
# is reported.
B=/tmp/runbin21/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin21 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections all-successful --action-frame gripper --no-transfer \
     --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     > /tmp/runs/$1-s$4.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do
  run t19-harvest-n20-all-successful-box-gripper harvest 20 $s &
  run w19-wipe-n20-all-successful-box-gripper wipe 20 $s &
done
for s in 4 5 6; do
  nice -n 10 bash -c "$(declare -f run); B=$B; run h18c-harvest-n5-all-successful-box-gripper harvest 5 $s" &
done
wait
touch /tmp/runs/e19.done
