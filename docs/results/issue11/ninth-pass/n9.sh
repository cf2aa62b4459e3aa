#!/bin/bash
# Ninth pass (written 2026-12-17 11:30 UTC, before any of these runs started). Binaries and options
# of the eighth pass's l9 runs (/tmp/runbin14: cf25270 plus --demonstrations), nothing changed:
#   c9: harvest, 5 demonstrations, --corrections successful, seeds 4-6 -- the independent check of
#       l9 (seeds 1-3, exploratory). Hypothesis: round 3 above round 0, McNemar exact p < 0.05
#       pooled over seeds 4-6.
#   w9: wipe, 5 demonstrations, --corrections successful, seeds 1-3 -- the other task from the
#       paper's kind of start (wipe's round 0 at N = 5 has never been run).
#   h9: harvest, 20 demonstrations (the default), --corrections successful, seeds 1-3 -- whether
#       successful corrections lift the N = 20 policy (47/60 at round 0 with blending, b6/b7) where
#       the default `absolute` did not.
# Three runs at a time (two cores), in this order; every run is reported.
B=/tmp/runbin14/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin14 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections successful --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
run c9-harvest-n5-successful harvest 5 4 & run c9-harvest-n5-successful harvest 5 5 &
run c9-harvest-n5-successful harvest 5 6 & wait
run w9-wipe-n5-successful wipe 5 1 & run w9-wipe-n5-successful wipe 5 2 &
run w9-wipe-n5-successful wipe 5 3 & wait
run h9-harvest-n20-successful harvest 20 1 & run h9-harvest-n20-successful harvest 20 2 &
run h9-harvest-n20-successful harvest 20 3 & wait
touch /tmp/runs/n9.done
