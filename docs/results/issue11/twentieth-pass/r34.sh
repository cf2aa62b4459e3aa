#!/bin/bash
# Twentieth pass (written 2026-12-24 17:19 UTC, before its runs). New binaries /tmp/runbin34
# (this commit: the harvest `failing` forecast follows the arm's line of motion to the fruit's
# depth); baseline binaries /tmp/runbin34base (da9dcc5, the forecast as every earlier run had it).
#
# Why (measured in the nineteenth pass, before this change): in grasp the sim's third `failing`
# clause judged a grasp at the fruit's depth with the gripper one step ahead (where the arm is
# heading now) while it is still up to 40 mm short in depth and closing the misalignment on its
# way in; 65-93 % of those spells in uncorrected episodes cleared with no grasp attempt, the
# expert presses on them, and under drc its offset and the policy then close the same error and
# overshoot together (61/70 DRC episodes against 2/72 absolute, seeds 1-3). The change, argued
# from the motion rather than from these results: the grasp happens at the fruit's depth, so
# the miss that matters is where the arm's present line of motion reaches that depth (or passes
# nearest the fruit, if that comes first: a reach aimed at the fruit stops there); an arm not
# moving along a line (under 1 mm to go, the backlash band) grasps where it is heading, as before.
# The new forecast never reads farther off than the old one, so it flags a subset of its spells.
# Nothing else changed: operator model, protocol and training as in r30h / r32h.
#
# Runs (harvest only: the change is in HarvestGuidance; wipe's episodes cannot change):
#   r34h: new binaries, h18's command exactly (as r30h), seeds 1-3; baseline r30h.
#   r34b: baseline binaries, drc-experiment's defaults (r32's command), seeds 20-22 (never run).
#   r34n: new binaries, the same command, seeds 20-22.
# Hypotheses (every one reported whatever it shows; counts pooled over each seed set):
#   H1 the change does what it argues: in round 0 (same pretrained policy as its baseline when
#      the demonstrations are unchanged -- checked: round 0's evaluation scene by scene) the DRC
#      phase's operator steps fall against the baseline's on the same scenes: fewer on more
#      scenes than more, two-sided sign test p < 0.05, on 1-3 (against r30h) and on 20-22
#      (against r34b).
#   H2 DRC costs no more operator steps than absolute: pooled over rounds 0-2, DRC / absolute
#      <= 1.0, on each seed set, new binaries (baseline 1-3 r30h: above 1 in every round).
#   C1 round 3 >= 0.8 and above round 0 by McNemar exact p < 0.05, on each seed set (new).
#   C2 the DRC intervention rate falls over rounds 0-2 (Jonckheere-Terpstra p < 0.05), on each
#      seed set (new).
#   Also reported: round 3 new against baseline on 20-22 (McNemar, same scenes), and the grasp
#   overshoot count (grasp_overshoot.py) on 1-3 against r30h's 61/70.
# The forecast is kept as the simulator's rule whatever C1/C2 show (it is argued from the motion,
# not from a result); H1 failing would mean it does not do what it argues and is reverted.
# A run that fails before its first episode is started again unchanged.
run() {  # bin name seed flags...
  local bin=$1 name=$2 seed=$3; shift 3
  $bin/experiment/drc-experiment --build-dir $bin --out /tmp/runs/$name-s$seed --seed $seed \
     --task harvest --no-transfer --no-multi-arm --no-ablation "$@" > /tmp/runs/$name-s$seed.out 2>&1
}
H18="--demonstrations 5 --corrections all-successful --action-frame gripper --chunk-blend-steps 6 --trainer-threads 2"
mkdir -p /tmp/runs
for s in 1 2 3; do run /tmp/runbin34 r34h-harvest-forecast-h18 $s $H18 & done
for s in 20 21 22; do run /tmp/runbin34base r34b-harvest-defaults-baseline $s & done
wait
for s in 20 21 22; do run /tmp/runbin34 r34n-harvest-defaults-forecast $s & done
wait
touch /tmp/runs/r34.done
