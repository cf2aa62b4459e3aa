#!/bin/bash
# Twentieth pass (written 2026-12-24 18:45 UTC, before its runs). Binaries /tmp/runbin37 (this
# commit: the simulated expert's `drc_counts_policy_motion`, off by default). Exploratory: an
# operator-model change made after seeing the twin measurements; no default changes in this
# pass whatever it shows.
#
# Why (twin_overshoot.py, twin_deviation.py, r36): DRC's first grasp presses overshoot where
# the policy alone over the same steps does not (55/60 against 12/60, seeds 1-3), with the
# uncorrected pose too (47/58): the expert delivers as offset the whole error it sees between
# the fruit and where the arm is heading one step ahead, while the policy closes the same error
# on its way in. The change, argued from how a person corrects with an offset that adds to the
# policy's own motion: under drc, near a hanging fruit, the expert corrects the miss the arm is
# heading for at the fruit's depth along its present line of motion (up to where that line
# passes nearest the fruit; under 1 mm of motion, where it is heading, as before), never more
# than the default's correction. Presses, absolute, teleop and every other phase unchanged, so
# the demonstrations, round 0's policy and round 0's absolute episodes are r30h's.
#   r37h: h18's command (as r30h) with --expert drc-counts-policy-motion=true, seeds 1-3.
# Hypotheses (round 0: the same policy on the same scenes as r30h):
#   P1 round-0 DRC operator steps fall against r30h's: fewer on more scenes than more, sign test
#      p < 0.05 (forecast_check.py);
#   P2 DRC first grasp presses overshooting (twin_overshoot.py) fewer than r30h's 17 / 21
#      (Fisher exact p < 0.05);
#   P3 round-0 DRC / absolute operator steps <= 1.0 (r30h: 4165 / 1493 = 2.79).
#   Also reported: rounds 1-3 (different policies from r30h's after round 0), C1, C2.
# A run that fails before its first episode is started again unchanged.
B=/tmp/runbin37/experiment/drc-experiment
run() {  # name seed
  $B --build-dir /tmp/runbin37 --out /tmp/runs/$1-s$2 --seed $2 --task harvest \
     --demonstrations 5 --corrections all-successful --action-frame gripper --chunk-blend-steps 6 \
     --trainer-threads 2 --expert drc-counts-policy-motion=true --no-transfer --no-multi-arm \
     --no-ablation > /tmp/runs/$1-s$2.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do run r37h-harvest-drc-counts-policy-motion $s & done
wait
touch /tmp/runs/r37.done
