#!/bin/bash
# Sixteenth pass, second script (written 2026-12-24 05:19 UTC, after seeing e19's round 0 and
# before any of these runs started). Binaries of 593e43a (/tmp/runbin22): behaviourally
# e80e541's (the fifteenth pass's) for a lockstep run; since then drc-experiment waits 60 s for
# its arms as for its servers, and the programs turn Abseil's lock-order checks off, neither of
# which changes what a lockstep run records.
#
# What e19 showed so far (descriptive, before its end): from 20 demonstrations in the gripper
# frame the pretrained wipe policy succeeds in 29 of 30 scenes and harvest's in 50 of 60, so on
# the default protocol round 3 can hardly be above round 0 on wipe. The paper's pretrained policy
# started at 0.15-0.3 from its 20 demonstrations; in this simulator that start is 5
# demonstrations (w13 0.17, t13 0.33 in the base frame; w18 0.47, h18 0.45 in the gripper frame).
# So the question for a main protocol of the paper's kind is whether one correction mode works on
# both tasks from 5 demonstrations in the gripper frame: harvest's all-successful did (h18, seeds
# 1-3, 0.83); wipe in the gripper frame has run only on the absolute takeovers (w18).
#
#   w20:  wipe, 5 demonstrations, all-successful, gripper, seeds 1-3 (the scenes of w13, base
#         frame, 5 -> 11/30, and of w18, absolute, 14 -> 26/30).
#   h18c: h18 on seeds 4-6, started again unchanged but for the binaries (its three starts in
#         e19.sh, at nice 10 beside six runs, failed: arms did not connect within 30 s; kept in
#         /tmp/runs/h18c-failed-start-s4..6), not niced.
# Hypotheses (pooled, McNemar exact on the paired scenes):
#   w20: round 3 above round 0 (p < 0.05) and at least 0.8; against w13 and w18 at round 3,
#        reported with p, no direction assumed.
#   h18c: round 3 above round 0 (p < 0.05) and at least 0.8.
# Rule, fixed now: if w20 holds both, w20 runs on seeds 4-6 (c20) next, and a main protocol of
# 5 demonstrations, all-successful, gripper frame is proposed for the README if c20 and h18c
# hold too. Every run is reported; a run that fails before its first episode is started again
# unchanged and reported.
B=/tmp/runbin22/experiment/drc-experiment
run() {  # name task seed
  $B --build-dir /tmp/runbin22 --out /tmp/runs/$1-s$3 --seed $3 --task $2 --demonstrations 5 \
     --corrections all-successful --action-frame gripper --no-transfer --no-multi-arm \
     --no-ablation --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$3.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do run w20-wipe-n5-all-successful-box-gripper wipe $s & done
for s in 4 5 6; do run h18c-harvest-n5-all-successful-box-gripper harvest $s & done
wait
touch /tmp/runs/e20.done
