#!/bin/bash
# Tenth pass, the slot t10.sh's rule opened (written 2026-12-23 15:33 UTC, after seeing t10 and
# w10 and before this run started): t10 pooled over seeds 1-3 went 20 -> 33 -> 35 -> 49/60, round
# 3 against round 0 29 gained / 0 lost and against l9's round 3 15 / 2 (McNemar p = 0.002), so
# t10's configuration runs on seeds 4-6, unchanged (/tmp/runbin16). Hypothesis (the independent
# check): round 3 above round 0, McNemar exact p < 0.05 pooled over seeds 4-6; also compared
# with c9 (the same seeds with `successful`: round 3 38/60) on the same scenes.
B=/tmp/runbin16/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin16 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections all-successful --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
run c10-harvest-n5-all-successful harvest 5 4 & run c10-harvest-n5-all-successful harvest 5 5 &
run c10-harvest-n5-all-successful harvest 5 6 & wait
touch /tmp/runs/c10.done
