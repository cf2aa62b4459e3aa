#!/bin/bash
# Twenty-third pass, second design (written 2026-12-25 01:53 UTC, after r43's round 0 and before r44's runs).
# Binaries /tmp/runbin44 (061c8b4).
# Chosen after seeing r43h's round 0 (seeds 1-3): DRC's operator steps rose (1652 -> 2368)
# while absolute's fell (1946 -> 881, the jaws rule). corrections_split.py on r43h's stores:
# 27 of the 38 DRC corrections took the gripper (jaws shut on nothing, 24 of them fired by the
# old 0.5 rule too) and 26 of those 27 ended as absolute after 22-182 drc steps: the policy,
# having shut its jaws, swung toward the box and back every ~3 s while the expert held the jaws
# open, and the offset chased it by up to 5 cm. drc-patience-excludes-gripper only let that
# chase run on until the offset cap; its premise (a drc press holding the gripper waits for the
# grasp) was wrong. Exploratory; no default changes whatever it shows.
#   --expert drc-gripper-takeover-as-absolute=true: under drc, a correction in which the expert
#     takes the gripper goes on as absolute at once (an escalation; the next correction is drc).
#   r44h: r43h's command (seeds 1-3) with it instead of drc-patience-excludes-gripper;
#   r44d: r43d's command (seeds 26-28) likewise. Baseline r43h / r43d: the same jaws rule, the
#         same round-0 policy (teleop is unchanged) and the same absolute sessions (neither
#         parameter acts in absolute: r44's round-0 absolute episodes must repeat r43's step
#         for step, a check).
# Hypotheses (pooled over the six seeds; sign and McNemar tests exact, two-sided):
#   T1 round-0 DRC operator steps fewer than absolute's on the same scenes (the paper: ~0.7):
#      DRC / absolute below 1 and DRC fewer on more scenes than more, sign test p < 0.05;
#   T2 round-0 DRC operator steps fewer than r43's on the same scenes, sign test p < 0.05;
#   T3 DRC / absolute operator steps over rounds 0-2 below 1.
#   Also reported: success of rounds 0-3 with Wilson intervals, round 3 against round 0 and
#   against r43's round 3 (McNemar, paired scenes), the DRC rate by round, corrections_split.py.
# A run that fails before its first episode is started again unchanged.
# `r44.sh d` runs r44d only and `r44.sh h` r44h only (at most six experiments at once on this
# host: r44d started while r43h's last rounds ran); no argument runs both.
PART=${1:-all}
B=/tmp/runbin44/experiment/drc-experiment
X="--expert jaws-shut-below=0.8 --expert drc-gripper-takeover-as-absolute=true"
mkdir -p /tmp/runs
[ "$PART" = d ] || for s in 1 2 3; do
  $B --build-dir /tmp/runbin44 --out /tmp/runs/r44h-harvest-jaws-takeover-s$s --seed $s \
     --task harvest --demonstrations 5 --corrections all-successful --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     --expert regrip-by-indexing=true $X > /tmp/runs/r44h-harvest-jaws-takeover-s$s.out 2>&1 &
done
[ "$PART" = h ] || for s in 26 27 28; do
  $B --build-dir /tmp/runbin44 --out /tmp/runs/r44d-harvest-defaults-jaws-takeover-s$s \
     --seed $s --task harvest --no-transfer --no-multi-arm --no-ablation \
     --expert regrip-by-indexing=true $X > /tmp/runs/r44d-harvest-defaults-jaws-takeover-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r44-$PART.done
