#!/bin/bash
# Eighth pass (fixed before running, 2026-12-17 08:40 UTC): how far do demonstrations alone carry
# this policy? Pretraining only (--rounds 0), on 40 and 80 teleop demonstrations instead of 20,
# everything else the sixth/seventh pass's command (blend 6, trainer threads 2); the first 20
# demonstrations and the evaluation scenes are those of b6/b7, so round 0 is paired scene by scene
# with b7-harvest-sS / b6-wipe-sS (N = 20). Every run is reported.
B=/tmp/runbin14/experiment/drc-experiment
run() { # task seed N
  $B --build-dir /tmp/runbin14 --out /tmp/runs/d8-$1-n$3-s$2 --seed $2 --task $1 --rounds 0 \
     --demonstrations $3 --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 \
     --trainer-threads 2 > /tmp/runs/d8-$1-n$3-s$2.out 2>&1
}
lane1() { run harvest 1 40; run harvest 1 80; run harvest 3 40; run wipe 1 40; run wipe 1 80; run wipe 3 80; }
lane2() { run harvest 2 40; run harvest 2 80; run harvest 3 80; run wipe 2 40; run wipe 2 80; run wipe 3 40; }
lane1 & lane2 & wait
touch /tmp/runs/d8.done
