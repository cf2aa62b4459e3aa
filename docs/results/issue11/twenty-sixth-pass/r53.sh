#!/bin/bash
# Twenty-sixth pass (written 2026-12-25 10:52 UTC, before r53's runs). Binaries /tmp/runbin53 (a
# build of the commit that extends the choice). r52 (r52.sh: --relabel-before-press-steps 13 when
# it relabelled before DRC presses only) was stopped at 10:40 UTC in its round-1 updates, before
# any result, because those updates' logs showed 13, 0 and 26 steps relabelled. Measured then on
# its stores (press_kinds.py -> press_kinds_r0.txt; round 0 does not depend on the choice): of
# the 42 presses in round 0's successful corrected episodes (seeds 1-3), 39 were takeovers (the
# expert's gripper takeovers, drc-gripper-takeover-as-absolute, and absolute's), 33 of them
# reopening jaws the policy had commanded shut; 494 of the 533 autonomous steps within 13 of a
# press preceded a takeover. The steps the twenty-fifth pass found failing before presses are
# mostly the policy closing its jaws too early, which a takeover then reopens.
# Changed after seeing that: before a takeover the relabelling now gives each of the policy's
# own steps among the N the opening the press executed first (the operator's first command;
# the pose kept); before a DRC press it still gives the pose the press's offset at release.
# Everything else is r52's: r45h's command (harvest, seeds 1-3) + --relabel-before-press-steps
# 13 (the operator model's reaction plus confirmation time, r49's), baselines r45h (without it)
# and r49h (the exclusion), r52's hypotheses and checks (r52.sh, r52_check.sh run on r53h).
# Exploratory; no default changes whatever it shows. Run beside r51, six runs at once.
B=/tmp/runbin53/experiment/drc-experiment
L="--relabel-before-press-steps 13"
X="--expert regrip-by-indexing=true --expert jaws-shut-below=0.8 --expert drc-gripper-takeover-as-absolute=true --expert confirm-failing-s=1.0"
mkdir -p /tmp/runs
for s in 1 2 3; do
  $B --build-dir /tmp/runbin53 --out /tmp/runs/r53h-harvest-confirm-relabel-s$s --seed $s \
     --task harvest --demonstrations 5 --corrections all-successful --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     $X $L > /tmp/runs/r53h-harvest-confirm-relabel-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r53.done
