#!/bin/bash
# Nineteenth pass (written 2026-12-24 14:23 UTC, before its runs). Binaries of 4ab9633
# (/tmp/runbin30, built on this session's fresh checkout). Seeds 1-3.
#
# A reproduction, and the stores for a measurement. /tmp/runs (the step-level stores of every
# earlier run) did not survive into this session; only the committed results.json did. Read from
# those (rate_by_outcome.py, nothing changed before it): on harvest the DRC intervention rate of
# episodes on scenes the same policy solved alone stays at 0.26-0.29 in rounds 0-2 (13 seeds)
# while the share of such scenes rises from 42/130 to 88/130, so the rate falls only as fast as
# that mix shifts; on wipe it falls while the policy alone improves (rounds 0-1) and stops with
# it (135/160 -> 133/160 solved alone). Why the expert holds the pedal for 29 % of the steps of an
# episode the policy would have finished alone needs the steps, which these runs store.
#
# Runs: h18's and w18's commands exactly (fifteenth-pass/h18.sh, w18.sh: the main protocol,
# trainer on 2 threads as they ran), nothing changed.
#   r30h: harvest, seeds 1-3.   r30w: wipe, seeds 1-3.
# Expected (the lockstep clock, issue 16): every episode's outcome and operator steps equal
# h18's / w18's (success and intervention rows of results.json, scene by scene). Any difference
# is reported as a failed reproduction with where it starts. A run that fails before its first
# episode is started again unchanged.
B=/tmp/runbin30/experiment/drc-experiment
run() {  # name task corrections seed
  $B --build-dir /tmp/runbin30 --out /tmp/runs/$1-s$4 --seed $4 --task $2 --demonstrations 5 \
     --corrections $3 --action-frame gripper --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do
  run r30h-harvest-n5-all-successful-box-gripper harvest all-successful $s &
  run r30w-wipe-n5-absolute-box-gripper wipe absolute $s &
done
wait
touch /tmp/runs/r30.done
