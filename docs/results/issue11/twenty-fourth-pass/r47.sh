#!/bin/bash
# Twenty-fourth pass, r46's baseline (written 2026-12-25 05:37 UTC, after r46's results).
# Binaries /tmp/runbin45. r46w (wipe, seeds 32-34, confirm-failing-s=1.0) met I1 and S, but with
# no run beside it on those seeds nothing says the parameter made the difference there. r47w
# runs r46's command without it (r42w's command) on seeds 32-34: the same demonstrations, round-0
# policy and evaluation (a check), the corrected sessions without the confirmation.
# Reported (exploratory): the DRC and absolute rate by round and I1 for r47w as for r46w; round
# 0's operator steps against r46w's on the same scenes (sign test); success by round and round
# 3 against r46w's round 3 (McNemar).
B=/tmp/runbin45/experiment/drc-experiment
mkdir -p /tmp/runs
for s in 32 33 34; do
  $B --build-dir /tmp/runbin45 --out /tmp/runs/r47w-wipe-regrip-by-indexing-s$s --seed $s \
     --task wipe --demonstrations 5 --corrections absolute --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     --expert regrip-by-indexing=true > /tmp/runs/r47w-wipe-regrip-by-indexing-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r47.done
