#!/bin/bash
# Sixteenth pass, third script (written 2026-12-24 06:57 UTC, before its runs): h18c as e20.sh
# fixed it (h18 on seeds 4-6: harvest from 5 demonstrations, all-successful, the gripper frame;
# binaries /tmp/runbin22 = 593e43a), started again unchanged after e20.sh's h18c was stopped
# unfinished for time (05:49, round 0's evaluation). Alone on the machine, so it finishes within
# the session. Hypotheses (e20.sh): round 3 above round 0 (McNemar exact p < 0.05, pooled over
# seeds 4-6) and at least 0.8; against c10 (base frame, no box, the same scenes) reported.
B=/tmp/runbin22/experiment/drc-experiment
run() {  # name task seed
  $B --build-dir /tmp/runbin22 --out /tmp/runs/$1-s$3 --seed $3 --task $2 --demonstrations 5 \
     --corrections all-successful --action-frame gripper --no-transfer --no-multi-arm \
     --no-ablation --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$3.out 2>&1
}
mkdir -p /tmp/runs
for s in 4 5 6; do run h18c-harvest-n5-all-successful-box-gripper harvest $s & done
wait
touch /tmp/runs/h18c.done
