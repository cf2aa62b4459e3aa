#!/bin/bash
# Eighth pass, part three (fixed 2026-12-17 09:50 UTC, after seeing l8-harvest-n5 round 3, before
# running anything else): which correction data teaches from a weak start. The l8 command with
# the ablation on and one round (--rounds 1): round 0, its corrections, one update of the round-0
# policy per correction mode (demos only, whole, interventions, successful, absolute,
# drc+absolute) evaluated on round 0's scenes, then round 1 (the default `absolute` update, which
# must repeat l8's round 1 exactly). Seeds 1-3, all reported. Binaries: /tmp/runbin14 (those of l8).
B=/tmp/runbin14/experiment/drc-experiment
abl() {
  $B --build-dir /tmp/runbin14 --out /tmp/runs/a8-harvest-n5-s$1 --seed $1 --task harvest \
     --demonstrations 5 --rounds 1 --no-transfer --no-multi-arm --chunk-blend-steps 6 \
     --trainer-threads 2 > /tmp/runs/a8-harvest-n5-s$1.out 2>&1
}
(abl 1; abl 3) & (abl 2) & wait
touch /tmp/runs/a8.done
