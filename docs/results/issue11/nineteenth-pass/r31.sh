#!/bin/bash
# Nineteenth pass (written 2026-12-24 15:13 UTC, before its runs). Binaries of f05d92f
# (/tmp/runbin31: the port fix). Seeds 13-15, harvest only.
#
# r30h (seeds 1-3, h18's command reproduced exactly) showed where harvest's DRC operator steps go
# (press_triggers.py, grasp_overshoot.py on its stores; nothing changed after it):
#   - on scenes the same policy solves alone the expert still presses, first in `grasp`, on a
#     `failing` spell that the uncorrected twin ends by itself in a median 0.3-0.5 s; DRC holds
#     the pedal there 1677, 1513, 1196 steps in rounds 0-2 against absolute's 253, 498, 353;
#   - in `grasp`, the DRC offset and the policy (which servos on the fruit through its wrist
#     camera) close the same error together and overshoot it: 61 of 70 DRC episodes with a grasp
#     press of >= 5 mm overshoot past half the offset, 2 of 72 absolute ones (Fisher p = 1e-27),
#     per press 16 %, 20 %, 54 % in rounds 0-2 (absolute 2 %, 3 %, 0 %).
# This run checks that on other seeds, and that m23h reproduces, with its stores.
# Runs: m23h's command exactly (seventeenth-pass/m23.sh: drc-experiment's defaults, harvest).
#   r31h: harvest, seeds 13-15.
# Expected: every episode the same as m23h's (same_results.py). Hypotheses (pooled over 13-15):
#   O1 in each of rounds 0-2, more DRC than absolute episodes with a grasp press of >= 5 mm
#      overshoot (grasp_overshoot.py; Fisher exact on episodes, p < 0.05 pooled over rounds,
#      and DRC's share above absolute's in each round);
#   O2 on scenes the policy solves alone, DRC pedal steps exceed absolute's in each round
#      (press_triggers.py), by at least 1.5 times pooled over rounds.
# Reported whatever they show. A run that fails before its first episode is started again
# unchanged.
B=/tmp/runbin31/experiment/drc-experiment
run() {  # name task seed
  $B --build-dir /tmp/runbin31 --out /tmp/runs/$1-s$3 --seed $3 --task $2 --no-transfer \
     --no-multi-arm --no-ablation > /tmp/runs/$1-s$3.out 2>&1
}
mkdir -p /tmp/runs
for s in 13 14 15; do
  run r31h-harvest-defaults harvest $s &
done
wait
touch /tmp/runs/r31.done
