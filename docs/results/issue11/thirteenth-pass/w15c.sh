#!/bin/bash
# Thirteenth pass (written 2026-12-23 23:27 UTC, before this run started): w15's check on seeds
# 4-6. w15 (twelfth pass, exploratory: wipe from 5 demonstrations, the sample box, --corrections
# absolute) rose from 5/30 to 13/30 on seeds 1-3 (9 gained / 1 lost, p = 0.021); its own rule was
# to check seeds 4-6 only if all its hypotheses held, and its second (above w13) failed, so this
# check is run as the independent test of the first: does training on the absolute takeovers
# alone lift wipe from a weak start on seeds it was not developed on? Same command and binaries
# (49a1774, /tmp/runbin18) as w15, seeds 4, 5, 6 (c13's 30 scenes; round 0 must repeat c13's
# episode for episode).
# Hypothesis (pooled over seeds 4-6, McNemar exact): round 3 above round 0 at p < 0.05. Reported
# beside it: against c13 (all-successful, the same scenes) at round 3. Every run is reported.
B=/tmp/runbin18/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin18 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections absolute --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
run w15c-wipe-n5-absolute-box wipe 5 4 & run w15c-wipe-n5-absolute-box wipe 5 5 &
run w15c-wipe-n5-absolute-box wipe 5 6 & wait
touch /tmp/runs/w15c.done
