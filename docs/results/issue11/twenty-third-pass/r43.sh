#!/bin/bash
# Twenty-third pass (written 2026-12-25 01:17 UTC, before its runs). Binaries /tmp/runbin43 (741121d).
# Exploratory: two operator-model rules measured in r41's stores (twenty-second pass), each
# behind a parameter whose default keeps every earlier run; no default changes whatever it shows.
#   --expert jaws-shut-below=0.8: jaws narrower than 0.8 of their stroke (16 mm, the narrowest
#     fruit) are shut on nothing while the fruit hangs; the expert takes the gripper and opens
#     them. The default 0.5 left r41's two absolute episodes (s1 scene 121003, s3 scene 323001)
#     holding 0.55 from the press to the episode's end (half_closed_holds_r41.txt).
#   --expert drc-patience-excludes-gripper=true: under drc, time holding a taken gripper does
#     not count toward drc_patience_s; of r41's 23 corrections escalated on the patience, 16 had
#     the gripper taken over for most of their drc part (escalations.txt).
#   r43h: r41h's command (seeds 1-3, harvest; r30h's protocol, regrip-by-indexing) with both;
#         baseline the committed r41h.
#   r43d: r41d's command (drc-experiment's defaults + regrip-by-indexing, harvest, seeds 26-28)
#         with both; baseline the committed r41d.
# Neither rule acts in teleop (the expert holds the gripper from the episode's start) or in wipe
# (no gripper action), so the demonstrations, round 0's policy, its evaluation and uncorrected
# episodes are the baselines' (to be checked); round 0's corrected episodes pair scene by scene.
# Hypotheses (pooled over the six seeds unless said; sign and McNemar tests exact, two-sided):
#   J  absolute: no round-0 absolute episode holds half-closed jaws to its end (r41: 2), and
#      round-0 absolute operator steps fewer than the baseline's (reported with the sign test);
#   E  escalations on the patience with the gripper taken over for most of the drc part: fewer
#      than r41's 16 (escalations.py); the mechanism, not a success criterion;
#   V1 round-0 DRC operator steps fewer than the baseline's: fewer on more scenes than more,
#      sign test p < 0.05 (also given per seed set);
#   V2 round-0 DRC operator steps fewer than absolute's on the same scenes (the paper: ~0.7):
#      DRC / absolute below 1 and DRC fewer on more scenes than more, sign test p < 0.05;
#   V3 DRC / absolute operator steps over rounds 0-2 below 1 and below the baseline's (1.36).
#   Also reported: success of rounds 0-3 with Wilson intervals, round 3 against round 0 and
#   against the baseline's round 3 (McNemar, paired scenes), the DRC rate by round.
# A run that fails before its first episode is started again unchanged.
B=/tmp/runbin43/experiment/drc-experiment
X="--expert jaws-shut-below=0.8 --expert drc-patience-excludes-gripper=true"
mkdir -p /tmp/runs
for s in 1 2 3; do
  $B --build-dir /tmp/runbin43 --out /tmp/runs/r43h-harvest-jaws-patience-s$s --seed $s \
     --task harvest --demonstrations 5 --corrections all-successful --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     --expert regrip-by-indexing=true $X > /tmp/runs/r43h-harvest-jaws-patience-s$s.out 2>&1 &
done
for s in 26 27 28; do
  $B --build-dir /tmp/runbin43 --out /tmp/runs/r43d-harvest-defaults-jaws-patience-s$s \
     --seed $s --task harvest --no-transfer --no-multi-arm --no-ablation \
     --expert regrip-by-indexing=true $X > /tmp/runs/r43d-harvest-defaults-jaws-patience-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r43.done
