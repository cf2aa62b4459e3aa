#!/bin/bash
# Twenty-second pass (written 2026-12-24 23:25 UTC, after seeing r41's round-0 operator steps and before any
# later result of r41). Binaries /tmp/runbin41 (e4acccf). Exploratory; no default changes
# whatever it shows.
# Seen first (r41's stores, round 0): with regrip-by-indexing the long DRC episodes of the
# approach churn are gone (seeds 1-3: eight of 300-380 operator steps down to 19-90), and on
# seeds 26-28 the DRC excess over absolute is in grasp (DRC-method grasp steps 457 of 956;
# absolute's grasp 244 of 673): the grasp overshoot of the DRC offset that
# drc-counts-policy-motion removed in r37/r38. Two absolute episodes of r41h (seeds 1 and 3)
# held a half-closed gripper from their press origin for the whole episode (566, 569 steps),
# which the expert's jaws rule (opening < 0.5) does not see as shut; absolute is the same in r42h.
#   r42h: r41h's command (seeds 1-3, harvest) with --expert drc-counts-policy-motion=true too;
#         baseline r41h (round 0's demonstrations, policy and absolute sessions are the same).
#   r42w: r39w's command (seeds 1-3, wipe) with regrip-by-indexing instead of
#         regrip-keeps-settle; baseline the committed r30w.
# Hypotheses:
#   X1 harvest round-0 DRC operator steps fewer than r41h's: fewer on more scenes than more,
#      sign test p < 0.05;
#   X2 harvest round-0 DRC / absolute below 1 and DRC fewer than absolute on more scenes than
#      more (sign test p < 0.05); also reported without the scenes whose absolute episode held a
#      half-closed gripper throughout;
#   X3 harvest DRC / absolute over rounds 0-2 below 1;
#   W1 wipe round-0 DRC operator steps fewer than r30w's (sign test p < 0.05);
#   W2 wipe round-0 DRC / absolute below 1 and DRC fewer than absolute on more scenes than
#      more (sign test p < 0.05).
#   Also reported: success of rounds 0-3 with Wilson intervals, round 3 against round 0 and
#   against the baseline's round 3 (McNemar), the DRC rate by round.
# The wipe runs start when r41d's have finished, the harvest runs when r41h's have (six
# experiments at most at once). A run that fails before its first episode is started again
# unchanged.
B=/tmp/runbin41/experiment/drc-experiment
mkdir -p /tmp/runs
while pgrep -f "out /tmp/runs/r41d-" > /dev/null; do sleep 20; done
for s in 1 2 3; do
  $B --build-dir /tmp/runbin41 --out /tmp/runs/r42w-wipe-regrip-by-indexing-s$s --seed $s \
     --task wipe --demonstrations 5 --corrections absolute --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     --expert regrip-by-indexing=true > /tmp/runs/r42w-wipe-regrip-by-indexing-s$s.out 2>&1 &
done
while pgrep -f "out /tmp/runs/r41h-" > /dev/null; do sleep 20; done
for s in 1 2 3; do
  $B --build-dir /tmp/runbin41 --out /tmp/runs/r42h-harvest-regrip-by-indexing-counts-policy-motion-s$s \
     --seed $s --task harvest --demonstrations 5 --corrections all-successful \
     --action-frame gripper --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 \
     --trainer-threads 2 --expert regrip-by-indexing=true --expert drc-counts-policy-motion=true \
     > /tmp/runs/r42h-harvest-regrip-by-indexing-counts-policy-motion-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r42.done
