#!/bin/bash
# Sixteenth pass, fourth script (written 2026-12-24 07:14 UTC, before its runs; binaries
# /tmp/runbin22 = 593e43a): h21, harvest from 5 demonstrations on the absolute takeovers alone
# (--corrections absolute) in the gripper frame, seeds 1-3 (h18's scenes, all-successful).
# Why: from 5 demonstrations in the gripper frame wipe meets the goal on `absolute` (w18, seeds
# 1-3 and 4-6) and not on `all-successful` (w20); harvest met it on seeds 1-3 on
# `all-successful` (h18). If harvest also learns from the takeovers alone, one mode from 5
# demonstrations serves both tasks.
# Hypotheses (pooled, McNemar exact): round 3 above round 0 (p < 0.05) and at least 0.8; against
# h18 at round 3 reported, no direction assumed. Rule: if both hold, h21 runs on seeds 4-6 next
# (the check). Every run is reported.
B=/tmp/runbin22/experiment/drc-experiment
run() {  # name task seed
  $B --build-dir /tmp/runbin22 --out /tmp/runs/$1-s$3 --seed $3 --task $2 --demonstrations 5 \
     --corrections absolute --action-frame gripper --no-transfer --no-multi-arm \
     --no-ablation --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$3.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do run h21-harvest-n5-absolute-box-gripper harvest $s & done
wait
touch /tmp/runs/h21.done
