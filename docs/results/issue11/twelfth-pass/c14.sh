#!/bin/bash
# c14: e14.sh's check on seeds 4-6, exactly as e14.sh pre-registered it (20:03 UTC 2026-12-23,
# before any twelfth-pass run). e14.sh's main process was stopped at 20:59 before it reached this
# part, so the same commands run here on their own (2026-12-23 22:55 UTC, thirteenth pass's first
# step; nothing was changed after seeing w14/t14). Binaries of 49a1774 (/tmp/runbin18).
# Hypotheses (e14.sh's): round 3 >= 0.8 and above round 0 (McNemar exact p < 0.05) on both
# tasks, pooled over seeds 4-6.
B=/tmp/runbin18/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin18 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections all-successful --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
mkdir -p /tmp/runs
for s in 4 5 6; do
  run c14-harvest-n20-all-successful-box harvest 20 $s &
  run c14-wipe-n20-all-successful-box wipe 20 $s &
done
wait
touch /tmp/runs/c14.done
