#!/bin/bash
# Twelfth pass (written 2026-12-23 20:03 UTC, before any of these runs started). Binaries of
# 49a1774 (/tmp/runbin18, the eleventh pass's w13/c13/t13 binaries; nothing after it changed
# behaviour, only comments and tests), drc-experiment's default protocol: 20 demonstrations,
# --corrections all-successful (the default since the eleventh pass), the sample box (an
# update that trains widens the diffusion sampler's clip box to its training data).
#
# Why: the README's figures for the default protocol (t11 harvest 47 -> 50/60, w12 wipe 22 ->
# 24/30) ran before the sample box; with the box, wipe from 5 demonstrations rose on seeds 1-3
# (w13) and harvest from 5 ended 6 scenes below t10 (t13, p = 0.21). This pass measures the
# default protocol as the code now runs it, on the development seeds and then on the check
# seeds, both fixed now:
#
#   t14: harvest, 20 demonstrations, seeds 1-3 (t11's 60 scenes; round 0 must repeat t11's
#        episode for episode, the box changes only updates).
#   w14: wipe, 20 demonstrations, seeds 1-3 (w12's 30 scenes; round 0 must repeat w12's).
#   then c14 = t14 and w14 on seeds 4-6, whatever t14 and w14 show.
# Hypotheses, each pooled over three seeds: round 3 >= 0.8 and above round 0 (McNemar exact
# p < 0.05) on both tasks (issue 11's goal); against t11 / w12 (no box) on the same scenes at
# round 3, reported with McNemar p, no direction assumed. From round 0 at 47/60 and 22/30 the
# test needs about 8 and 6 more scenes gained than lost: failing it is the likely outcome.
# Six at once (two cores; the lockstep clock makes each run repeat whatever the load); a run that
# fails before its first episode is started again unchanged and reported; every run is reported.
B=/tmp/runbin18/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin18 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections all-successful --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do
  run t14-harvest-n20-all-successful-box harvest 20 $s &
  run w14-wipe-n20-all-successful-box wipe 20 $s &
done
wait
touch /tmp/runs/e14.done
for s in 4 5 6; do
  run c14-harvest-n20-all-successful-box harvest 20 $s &
  run c14-wipe-n20-all-successful-box wipe 20 $s &
done
wait
touch /tmp/runs/c14.done
