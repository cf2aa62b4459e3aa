#!/bin/bash
# Twelfth pass, exploratory (written 2026-12-23 21:00 UTC after measuring w13's and c13's stores,
# before this run started). Binaries of 49a1774 (/tmp/runbin18), w13's command (wipe, 5
# demonstrations, the sample box) with --corrections absolute: the update trains on the absolute
# episodes' takeover steps only, nothing else changed.
#
# Why (measured, twelfth-pass/ink_left.py, hover.py, press_lead*.py): at round 3, 20 of the 60
# wipe evaluation scenes of w13 and c13 (seeds 1-6) never erased any ink; 14 never touched the
# board, 10 of them hovering within 0-7 mm of it. 2-10 mm from the board the round-3 policy's
# target leads the gripper toward it by more than the 3 mm a press needs in 1-5 % of the steps
# (c13 seed 5, w13 seed 1), the demonstrations in 54-69 %. There the successful corrected
# episodes of rounds 0-2 that the updates train on hold 77-92 times the demonstrations' steps,
# and of those the policy's own autonomous steps (53-58 % of them) press in 12-13 %, DRC's held
# steps in 18-19 %, DRC's decaying steps in 10-18 %, the absolute takeovers in 40-44 %.
#
#   w15: wipe, 5 demonstrations, --corrections absolute, seeds 1-3 (w13's 30 scenes; round 0
#        must repeat w13's episode for episode).
# Hypotheses (pooled, McNemar exact p < 0.05): round 3 above round 0; round 3 above w13's
# round 3 (11/30) on the same scenes; and the mechanism: 2-10 mm from the board the round-3
# policy presses (> +3 mm lead) in more of its steps than w13's (press_lead.py). Seeds 4-6 check
# it only if it holds. Every run is reported.
B=/tmp/runbin18/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin18 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections absolute --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
run w15-wipe-n5-absolute-box wipe 5 1 & run w15-wipe-n5-absolute-box wipe 5 2 &
run w15-wipe-n5-absolute-box wipe 5 3 & wait
touch /tmp/runs/w15.done
