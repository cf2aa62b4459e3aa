#!/bin/bash
# Twenty-fifth pass (written 2026-12-25 07:36 UTC, before r49's runs). Binaries /tmp/runbin49.
# Measured first, on the stores of r45h (harvest, seeds 1-3) and r45d (26-28), nothing changed
# for it:
#   - Where the rate stays (r45's twins, rounds 1-2): scenes the policy solves alone now often
#     take a missed grasp and a second attempt (r45h seed 2 round 1: all 3 solved scenes 2-3
#     attempts; round 0: one attempt on every solved scene), which the operator presses for.
#   - What the updates learn from (before_press.py, before_press_r45.txt): the all-successful
#     D_H of rounds 0-1 holds the policy's own steps before each press. Of the autonomous steps
#     within 13 of a press (the operator model's 0.3 s reaction delay plus its 1 s
#     confirm-failing-s, at 10 Hz: the stretch a press judges), 1977 of 1989 had the sim
#     predicting failure, and they are 69 % of all failing autonomous steps in D_H (1977 of
#     2873); they hold 17 of the 38 missed grasps of D_H's autonomous steps. An update trained
#     on whole episodes learns these steps as the labels of their states: the mistake the
#     operator pressed to put right.
# Changed after seeing that (the trainer's step choice; off by default, so every earlier run
# reproduces): drc-experiment --exclude-before-press-steps 13 (CorrectionSelection
# .exclude_before_press_steps): every update leaves out the policy's own steps among the 13
# before each press. 13 is the operator model's own judgement time (reaction_delay_s +
# confirm_failing_s), fixed from the model's parameters, not from these counts. Exploratory; no
# default changes whatever it shows. Wipe retrains on `absolute` (takeover steps only), where
# the exclusion leaves out nothing, so no wipe run.
#   r49h: r45h's command (harvest, seeds 1-3) + --exclude-before-press-steps 13; baseline r45h.
#   r49d: r45d's command (harvest, drc-experiment's defaults, seeds 26-28) + it; baseline r45d.
# The round-0 policy, its evaluation and its corrected sessions do not depend on the exclusion:
# each must equal its baseline's scene by scene (a check that the binaries reproduce r45's).
# Hypotheses (sign, McNemar and trend tests exact or as drc-experiment --summarize gives them),
# harvest pooled over r49h and r49d (six seeds), each also reported per seed set:
#   I1 the DRC intervention rate falls over rounds 0-2: --summarize's trend test p < 0.05;
#   I4 rounds 1-2 DRC operator steps fewer than r45's on the same scenes (sign test p < 0.05);
#      the same for absolute, reported;
#   S  round 3 at least 0.8 and above round 0 (McNemar p < 0.05), and round 3 against r45's
#      round 3 on the same scenes (McNemar; reported either way).
#   Also: presses on scenes the twin solves (twin_presses.py) and the twins' grasp attempts on
#   solved scenes, against r45.
# A run that fails before its first episode is started again unchanged.
B=/tmp/runbin49/experiment/drc-experiment
E="--exclude-before-press-steps 13"
X="--expert regrip-by-indexing=true --expert jaws-shut-below=0.8 --expert drc-gripper-takeover-as-absolute=true --expert confirm-failing-s=1.0"
mkdir -p /tmp/runs
for s in 1 2 3; do
  $B --build-dir /tmp/runbin49 --out /tmp/runs/r49h-harvest-confirm-exclude-s$s --seed $s \
     --task harvest --demonstrations 5 --corrections all-successful --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     $X $E > /tmp/runs/r49h-harvest-confirm-exclude-s$s.out 2>&1 &
done
for s in 26 27 28; do
  $B --build-dir /tmp/runbin49 --out /tmp/runs/r49d-harvest-defaults-confirm-exclude-s$s \
     --seed $s --task harvest --no-transfer --no-multi-arm --no-ablation $X $E \
     > /tmp/runs/r49d-harvest-defaults-confirm-exclude-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r49.done
