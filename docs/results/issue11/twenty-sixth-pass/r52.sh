#!/bin/bash
# Twenty-sixth pass (written 2026-12-25 10:07 UTC, before r52's runs; the twenty-fifth pass's
# results are its basis). Binaries /tmp/runbin52 (a build of the commit that adds the choice).
# What the twenty-fifth pass measured: harvest's updates learn the policy's own steps before
# each press, which the simulator nearly all predicted to fail (1977 of 1989 within 13 of a
# press); leaving them out (r49, --exclude-before-press-steps 13) cut the operator's steps in
# rounds 1-2 on the same scenes but cost success (round 3 83/120 against 98/120, p = 0.011):
# they are a third of D_H's grasp-phase samples, so dropping them also drops what the grasp is
# learned from.
# Changed after seeing that (the trainer's step choice; off by default, so every earlier run
# reproduces): drc-experiment --relabel-before-press-steps 13 (CorrectionSelection
# .relabel_before_press_steps): every update keeps those steps but gives each of the policy's
# own steps among the 13 before a DRC press the offset the operator had reached when releasing
# that press (target v ∘ a_t, the opening kept): the correction the press would have applied
# had the operator reacted at once. Takeover presses (gripper corrections, with
# drc-gripper-takeover-as-absolute) relabel nothing. 13 is r49's, the operator model's reaction
# plus confirmation time, not chosen from any count. Exploratory; no default changes whatever it
# shows.
#   r52h: r45h's command (harvest, seeds 1-3) + --relabel-before-press-steps 13; baselines r45h
#         (the same without it) and r49h (with the exclusion instead).
# Round 0 (policy, evaluation, corrected sessions) does not depend on the choice: it must equal
# r45h's scene by scene (the check that the rebuilt binaries reproduce r45's).
# Hypotheses (as r49's; sign, McNemar and trend tests exact or as --summarize gives them):
#   I1 the DRC intervention rate falls over rounds 0-2: --summarize's trend test p < 0.05;
#   I4 rounds 1-2 DRC operator steps fewer than r45h's on the same scenes (sign test p < 0.05);
#      absolute's reported;
#   S  round 3 at least 0.8 and above round 0 (McNemar p < 0.05); round 3 against r45h's and
#      r49h's on the same scenes (McNemar; reported either way).
# Also reported: the trainer's relabelled-step counts (the runs' logs) and round 3's failures.
# Run beside r51 (twenty-fifth pass), six runs at once. A run that fails before its first
# episode is started again unchanged.
B=/tmp/runbin52/experiment/drc-experiment
L="--relabel-before-press-steps 13"
X="--expert regrip-by-indexing=true --expert jaws-shut-below=0.8 --expert drc-gripper-takeover-as-absolute=true --expert confirm-failing-s=1.0"
mkdir -p /tmp/runs
for s in 1 2 3; do
  $B --build-dir /tmp/runbin52 --out /tmp/runs/r52h-harvest-confirm-relabel-s$s --seed $s \
     --task harvest --demonstrations 5 --corrections all-successful --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     $X $L > /tmp/runs/r52h-harvest-confirm-relabel-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r52.done
