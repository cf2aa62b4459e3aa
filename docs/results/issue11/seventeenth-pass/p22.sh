#!/bin/bash
# Seventeenth pass (written 2026-12-24 08:12 UTC, before any of these runs started; it waits for
# c19.sh's runs to finish so that at most six run at once). Binaries of 593e43a (/tmp/runbin22).
#
# Why: from 5 demonstrations (a round 0 of 0.3-0.45, the paper's kind of start) in the gripper
# frame each task met issue 11's goal with its own correction mode, chosen after seeing results:
# harvest on `all-successful` (h18 seeds 1-3 27 -> 50/60; h18c seeds 4-6 18 -> 47/60; h21 on
# `absolute` 44/60), wipe on `absolute` (w18 seeds 1-3 14 -> 26/30, w18c 4-6 26/30, w18d 7-9
# 22/30; w20 on `all-successful` 22/30). A protocol picked after its results needs fresh seeds:
# seeds 10-12 have never been run by any pass.
#
#   p22h: harvest, 5 demonstrations, --corrections all-successful, gripper, seeds 10-12.
#   p22w: wipe, 5 demonstrations, --corrections absolute, gripper, seeds 10-12.
# Hypotheses, pooled over seeds 10-12, McNemar exact on the paired scenes: on each task round 3
# >= 0.8 and above round 0 at p < 0.05 (issue 11's goal); the intervention rate (DRC) falls from
# round 0 to round 2 (the paper's other claim; h18c's was flat, w18's fell).
# Decision rule, fixed now: if the goal holds on both tasks here, drc-experiment's main protocol
# becomes this one (5 demonstrations, the correction mode per task as above), said to be chosen
# after the fifteenth and sixteenth passes and checked here; if it fails on either task the
# defaults stay and the results README says by how much.
# A run that fails before its first episode is started again unchanged and reported; every run
# is reported.
B=/tmp/runbin22/experiment/drc-experiment
run() {  # name task corrections seed
  $B --build-dir /tmp/runbin22 --out /tmp/runs/$1-s$4 --seed $4 --task $2 --demonstrations 5 \
     --corrections $3 --action-frame gripper --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
mkdir -p /tmp/runs
while [ ! -e /tmp/runs/c19.done ]; do sleep 30; done
for s in 10 11 12; do
  run p22h-harvest-n5-all-successful-box-gripper harvest all-successful $s &
  run p22w-wipe-n5-absolute-box-gripper wipe absolute $s &
done
wait
touch /tmp/runs/p22.done
