#!/bin/bash
# Eighteenth pass (written 2026-12-24 11:17 UTC, before its runs). Binaries of 7d9e687
# (/tmp/runbin24). Development run, seeds 1-3.
#
# Measured first (nothing changed before it): in the gripper frame, the default since the
# fifteenth pass, the pretrained policies' targets follow their observed pose almost wholly
# (bench/policy_service/policy_sensitivity, diagonal mean, round-0 evaluation observations of
# seed 1: harvest 0.933, wipe 0.953; base-frame policies measured 0.34-0.53). drc-arm's default
# `--policy-pose measured` shows the policy the pose the DRC offset has already moved, so with
# such a policy the offset is re-added at every chunk (0.8 s) instead of once: the arm does not
# "revert to its original trajectory" as the offset decays (the paper, Sec. III), and a
# correction the expert holds keeps moving the arm until it takes its hand back. `uncorrected`
# (built in issue 11's first pass, tried then only in the base frame) shows the policy its pose
# with the applied offset taken out, so the offset is applied once.
#
# Runs: h18's and w18's commands (the main protocol: 5 demonstrations, harvest all-successful,
# wipe absolute, gripper, blend 6, trainer on 2 threads as they ran) with
# `--policy-pose uncorrected` and nothing else changed.
#   u25h: harvest, seeds 1-3.   u25w: wipe, seeds 1-3.
# Check first: round-0 evaluation and absolute-corrected episodes do not see an offset, so they
# must equal h18's / w18's scene by scene (same pretrained policy); if not, the round-0 DRC
# comparison below is paired by scene only, and is reported as such.
# Hypotheses (pooled over seeds 1-3, against h18 / w18 on the same scenes):
#   H1 round 0's DRC-corrected episodes take fewer operator steps (held + escalated takeover)
#      than h18's / w18's, per scene (Wilcoxon signed-rank, two-sided, p < 0.05), on each task.
#   H2 DRC / absolute operator steps below 1 in each of rounds 0-2 (pooled steps), each task.
#   H3 the DRC intervention rate (mean over seeds) falls from round 0 to 1 and from 1 to 2.
#   H4 round 3 >= 0.8 and above round 0 (McNemar exact, p < 0.05), and not below h18's / w18's
#      round 3 by McNemar exact p < 0.05, on each task.
# Rule: if H1 and H4 hold on both tasks, the same change is checked on seeds 13-15 against m23
# (the main protocol by its defaults, trainer on 1 thread) with `--policy-pose uncorrected`
# added, and becomes drc-experiment's default only if H1 and H4 hold there too. Reported
# whatever it shows. A run that fails before its first episode is started again unchanged.
B=/tmp/runbin24/experiment/drc-experiment
run() {  # name task corrections seed
  $B --build-dir /tmp/runbin24 --out /tmp/runs/$1-s$4 --seed $4 --task $2 --demonstrations 5 \
     --corrections $3 --action-frame gripper --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 --policy-pose uncorrected > /tmp/runs/$1-s$4.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do
  run u25h-harvest-uncorrected harvest all-successful $s &
  run u25w-wipe-uncorrected wipe absolute $s &
done
wait
touch /tmp/runs/u25.done
