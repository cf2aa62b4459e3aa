#!/bin/bash
# Fifteenth pass (written 2026-12-24 03:36 UTC, after w18 on seeds 1-3 and before these runs):
# w18's independent checks, w18.sh's rule ("seeds 4-6 only if (3) holds": w18's round 3, 26/30,
# was above w15's 13/30, 15 gained / 2 lost, p = 0.002). The same command and binaries
# (/tmp/runbin20, e80e541):
#   w18c: seeds 4-6 (w15c's scenes);  w18d: seeds 7-9 (w15d's scenes), added here before either
#   ran, as the third seed set the thirteenth pass used for w15.
# Hypotheses on each set (pooled over its three seeds, McNemar exact): round 3 above round 0
# (p < 0.05); round 3 above the base-frame run on the same scenes (w15c, w15d) (p < 0.05); round
# 3 at least 0.8. Every run is reported.
B=/tmp/runbin20/experiment/drc-experiment
run() {  # name seed
  $B --build-dir /tmp/runbin20 --out /tmp/runs/$1-s$2 --seed $2 --task wipe --demonstrations 5 \
     --corrections absolute --action-frame gripper --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$2.out 2>&1
}
for s in 4 5 6; do run w18c-wipe-n5-absolute-box-gripper $s & done
for s in 7 8 9; do run w18d-wipe-n5-absolute-box-gripper $s & done
wait
touch /tmp/runs/w18c.done
