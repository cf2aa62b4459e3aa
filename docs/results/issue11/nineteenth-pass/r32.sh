#!/bin/bash
# Nineteenth pass (written 2026-12-24 15:54 UTC, before its runs). Binaries of 3deb8a9
# (/tmp/runbin32). Seeds 17-19, never run before by any pass.
#
# An independent check of the main protocol as drc-experiment runs it by default (m23's command:
# 5 demonstrations, per-task corrections, gripper frame, retrain from the pretrained policy),
# nothing changed, on seeds no pass has seen (seeds 1-16 have all been run).
#   r32h: harvest, seeds 17-19.   r32w: wipe, seeds 17-19.
# Hypotheses (pooled over 17-19, as the Done-when):
#   C1 round 3 >= 0.8 and above round 0 by McNemar exact p < 0.05, on each task;
#   C2 the DRC intervention rate falls over rounds 0-2 (Jonckheere-Terpstra p < 0.05, report.md
#      / --summarize), on each task.
# Reported whatever they show. A run that fails before its first episode is started again
# unchanged.
B=/tmp/runbin32/experiment/drc-experiment
run() {  # name task seed
  $B --build-dir /tmp/runbin32 --out /tmp/runs/$1-s$3 --seed $3 --task $2 --no-transfer \
     --no-multi-arm --no-ablation > /tmp/runs/$1-s$3.out 2>&1
}
mkdir -p /tmp/runs
for s in 17 18 19; do
  run r32h-harvest-defaults harvest $s &
  run r32w-wipe-defaults wipe $s &
done
wait
touch /tmp/runs/r32.done
