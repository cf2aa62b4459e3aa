#!/bin/bash
# Eighth pass, part four (written 2026-12-17 10:21 UTC, after seeing the a8 ablation of seeds 2-3
# and before seed 1's finished): if the ablation pooled over seeds 1-3 shows a correction mode
# above round 0 at McNemar p < 0.05, run the main protocol at N = 5 with that mode (the lowest
# p) as --corrections, seeds 1-3, everything else as l8. Exploratory: the mode is chosen on the
# same scenes it is then run on.
MODE=$1
B=/tmp/runbin14/experiment/drc-experiment
learn() {
  $B --build-dir /tmp/runbin14 --out /tmp/runs/l9-harvest-n5-$MODE-s$1 --seed $1 --task harvest \
     --demonstrations 5 --corrections $MODE --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/l9-harvest-n5-$MODE-s$1.out 2>&1
}
learn 1 & learn 2 & learn 3 & wait
touch /tmp/runs/l9.done
