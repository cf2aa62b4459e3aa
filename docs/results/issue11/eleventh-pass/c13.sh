#!/bin/bash
# Eleventh pass, the check of w13 (written 2026-12-23 18:50 UTC, after seeing w13 and before this
# run started): w13 (wipe, 5 demonstrations, all-successful, the sample box; /tmp/runbin18) went
# 5 -> 6 -> 10 -> 11/30 on seeds 1-3, round 3 against round 0 6 gained / 0 lost, McNemar exact
# p = 0.031 (its other hypothesis, above w10's round 3, failed: 5 / 2, p = 0.45). Its
# configuration runs unchanged on seeds 4-6, the independent check. Hypothesis: round 3 above
# round 0, McNemar exact p < 0.05 pooled over seeds 4-6. Every run is reported.
B=/tmp/runbin18/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin18 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections all-successful --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
run c13-wipe-n5-all-successful-box wipe 5 4 & run c13-wipe-n5-all-successful-box wipe 5 5 &
run c13-wipe-n5-all-successful-box wipe 5 6 & wait
touch /tmp/runs/c13.done
