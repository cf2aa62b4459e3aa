#!/bin/bash
# Eleventh pass (written 2026-12-23 18:49 UTC, after seeing w13 and before this run started):
# the sample box changes every warm-started diffusion update, harvest's too, and t10, c10 and
# t11 ran before it. t13 = t10's command (harvest, 5 demonstrations, all-successful, seeds 1-3)
# with the box binaries (/tmp/runbin18, as w13 and c13). Hypotheses: round 3 above round 0
# (McNemar exact p < 0.05 pooled), and round 3 not below t10's round 3 (49/60) on the same
# scenes by a McNemar exact p < 0.05 (the box does not cost harvest what it gives wipe).
# Started beside c13; if the session ends first, the next one collects it. Every run is reported.
B=/tmp/runbin18/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin18 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections all-successful --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
run t13-harvest-n5-all-successful-box harvest 5 1 & run t13-harvest-n5-all-successful-box harvest 5 2 &
run t13-harvest-n5-all-successful-box harvest 5 3 & wait
touch /tmp/runs/t13.done
