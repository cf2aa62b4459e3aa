#!/bin/bash
# Thirteenth pass, exploratory (written 2026-12-24 00:42 UTC after the fit measurements, before
# this run started): w15's command (wipe, 5 demonstrations, the sample box, --corrections
# absolute; binaries of 49a1774 in /tmp/runbin18) with --update-epochs 1500 instead of 500.
#
# Why (measured, w13_fit.txt): round 1's policy fits the corrected steps it was trained on only
# to 8-29 mm on average (the absolute takeovers worst, 15-29 mm), against 0.8-2.1 mm for the
# demonstrations near the board; under equal mixing each correction sample is drawn 7-8 times
# less often than each demonstration sample. Three times the update epochs draws each
# correction sample three times as often (about 0.5 draws per epoch).
#
#   w16: seeds 1-3 (w15's 30 scenes; round 0 must repeat w15's episode for episode).
# Hypotheses (pooled, McNemar exact): round 3 above round 0 (p < 0.05); round 3 above w15's
# round 3 (13/30) on the same scenes (p < 0.05); and the mechanism: round 1's policy fits round
# 0's takeover steps more closely than w15's round-1 policy (policy_replay + fit_by_segment.py).
# Every run is reported; seeds 4-6 only if the second hypothesis holds.
B=/tmp/runbin18/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin18 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections absolute --update-epochs 1500 --no-transfer \
     --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     > /tmp/runs/$1-s$4.out 2>&1
}
run w16-wipe-n5-absolute-box-e1500 wipe 5 1 & run w16-wipe-n5-absolute-box-e1500 wipe 5 2 &
run w16-wipe-n5-absolute-box-e1500 wipe 5 3 & wait
touch /tmp/runs/w16.done
