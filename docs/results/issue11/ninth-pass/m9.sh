#!/bin/bash
# Ninth pass, mixing (written 2026-12-17 11:39 UTC, before any n9 run had finished and before
# the --mixing flag existed in a binary). Why: in l9's round-3 update (5 demonstrations,
# `successful`) equal mixing drew each of 563 demonstration samples 4.1 times per epoch and each
# of 3888 correction samples 0.6 times: the corrections the loop collects are down-weighted more
# every round. m9 repeats l9 (harvest, 5 demonstrations, --corrections successful, seeds 1-3)
# with --mixing proportional, binaries of the commit that adds the flag (/tmp/runbin15).
# Round 0 has no corrections, so it must repeat l9's round 0 scene by scene (a check that these
# binaries behave as l9's). Comparison, fixed now: round 3 against l9's round 3 on the same 60
# scenes (McNemar exact), and round 3 against round 0.
B=/tmp/runbin15/experiment/drc-experiment
run() {  # seed
  $B --build-dir /tmp/runbin15 --out /tmp/runs/m9-harvest-n5-successful-proportional-s$1 \
     --seed $1 --task harvest --demonstrations 5 --corrections successful --mixing proportional \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     > /tmp/runs/m9-harvest-n5-successful-proportional-s$1.out 2>&1
}
run 1 & run 2 & run 3 & wait
touch /tmp/runs/m9.done
