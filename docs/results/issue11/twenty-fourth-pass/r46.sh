#!/bin/bash
# Twenty-fourth pass, a check on fresh seeds (written 2026-12-25 05:05 UTC, after r45w's
# results and before r45h's and r45d's had finished). Binaries /tmp/runbin45.
# r45w (wipe, seeds 1-3) met I1: its DRC intervention rate fell 0.204 -> 0.109 -> 0.059 (each
# round below the one before, p = 0.010, 0.019; trend p = 5e-05; baseline r42w 0.254 -> 0.124
# -> 0.132). r46 runs the same command on wipe seeds 32-34, which no pass has run, to see
# whether that holds on other seeds. Nothing is changed for it; exploratory; no baseline run
# (the hypotheses are within the run).
#   I1 the DRC intervention rate falls over rounds 0-2: --summarize's trend test p < 0.05,
#      and each round's mean below the round before;
#   S  round 3 at least 0.8 and above round 0 (McNemar p < 0.05), pooled over the three seeds.
# Starts when r45h has ended (at most six experiments at once on this host).
B=/tmp/runbin45/experiment/drc-experiment
mkdir -p /tmp/runs
while pgrep -f "out /tmp/runs/r45h-" > /dev/null; do sleep 20; done
for s in 32 33 34; do
  $B --build-dir /tmp/runbin45 --out /tmp/runs/r46w-wipe-regrip-by-indexing-confirm-s$s --seed $s \
     --task wipe --demonstrations 5 --corrections absolute --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     --expert regrip-by-indexing=true --expert confirm-failing-s=1.0 \
     > /tmp/runs/r46w-wipe-regrip-by-indexing-confirm-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r46.done
