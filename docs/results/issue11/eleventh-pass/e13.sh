#!/bin/bash
# Eleventh pass, second part (written 2026-12-23 18:25 UTC, before any of these runs started and
# before their binaries were built). Binaries of the commit that adds the sample box
# (Normalization.sample_min/max, policy_service/trainer.cc WidenSampleBox), copied to
# /tmp/runbin18; everything else is w10's command (tenth pass), nothing changed.
#
# Why, measured in w10's stores before this change (/tmp/an/clip.py, kept as
# eleventh-pass/clip.py): the learned wipe policies never put a target outside the 5
# demonstrations' action range (0.000 of every round's evaluation steps, seeds 1-3), while the
# corrected episodes they retrain on do (seed 1: 40 % of the DRC-corrected steps outside the
# demonstrations' x range; seed 2: 38 % outside their z range), and 19-32 % of round 3's steps
# sit within 1 mm of a z edge of that range. A warm start keeps the parent's normalisation and
# the diffusion sampler clipped every chunk to [-1, 1], i.e. to the demonstrations' range: a
# stain beyond the demonstrated ones could not be reached by any update. The change: an update
# that trains widens the clip box to its training data (normalisation and weights unchanged;
# round 0 is untouched and must repeat w10's episode for episode).
#
#   w13: wipe, 5 demonstrations, --corrections all-successful, seeds 1-3 (w10's scenes).
#        Hypotheses: round 3 above w10's round 3 (8/30) on the same scenes and above its own
#        round 0 (McNemar exact p < 0.05 each, pooled); and the mechanism: round 3's evaluation
#        targets leave the demonstrations' range (clip.py). Every run is reported.
# Three at once (two cores; the lockstep clock makes each run repeat whatever the load).
B=/tmp/runbin18/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin18 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections all-successful --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
run w13-wipe-n5-all-successful-box wipe 5 1 & run w13-wipe-n5-all-successful-box wipe 5 2 &
run w13-wipe-n5-all-successful-box wipe 5 3 & wait
touch /tmp/runs/e13.done
