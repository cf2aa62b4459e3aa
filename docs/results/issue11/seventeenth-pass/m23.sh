#!/bin/bash
# Seventeenth pass (written 2026-12-24 09:29 UTC, before its runs). Binaries of f458714
# (/tmp/runbin23): drc-experiment's main protocol as a user runs it now, by its defaults only
# (5 demonstrations, --corrections per-task, --action-frame gripper, --chunk-blend-steps 6,
# --trainer-threads 1), without the ablation, transfer and multi-arm phases, on seeds 13-15,
# which no pass has run.
#
# Why: p22 checked the protocol with its flags written out and the trainer on 2 threads; this
# checks that the defaults are that protocol and that its result holds on another fresh seed set
# (the trainer's thread count changes the floating-point order, so the runs are not p22's
# repeated, only the same protocol).
#   m23h: harvest, seeds 13-15.   m23w: wipe, seeds 13-15.
# Hypotheses, pooled over the three seeds, McNemar exact on the paired scenes: on each task round
# 3 >= 0.8 and above round 0 at p < 0.05. No default changes on this result; it is reported
# whatever it shows, beside p22.
# A run that fails before its first episode is started again unchanged and reported.
B=/tmp/runbin23/experiment/drc-experiment
run() {  # name task seed
  $B --build-dir /tmp/runbin23 --out /tmp/runs/$1-s$3 --seed $3 --task $2 --no-transfer \
     --no-multi-arm --no-ablation > /tmp/runs/$1-s$3.out 2>&1
}
mkdir -p /tmp/runs
for s in 13 14 15; do
  run m23h-harvest-defaults harvest $s &
  run m23w-wipe-defaults wipe $s &
done
wait
touch /tmp/runs/m23.done
