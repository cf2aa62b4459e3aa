#!/bin/bash
# Eleventh pass (written 2026-12-23 17:12 UTC, before any of these runs started). Binaries of
# 1668cf3 (/tmp/runbin17, the tenth pass's w11 binaries; 3c2ce57 after it changed no behaviour),
# the tenth pass's command with the protocol's default start of 20 demonstrations, nothing else
# changed.
#
# Why: from 5 demonstrations `all-successful` lifts harvest to 49/60 (t10, seeds 1-3) and 47/60
# (c10, seeds 4-6), both above round 0, but drc-experiment's default start is 20
# demonstrations, where `all-successful` has never run; its defaults (`absolute` for harvest,
# `whole` for wipe) stay until it has. This pass measures it there:
#
#   t11: harvest, 20 demonstrations, --corrections all-successful, seeds 1-3. Compared on the
#        same 60 scenes with b7 (default `absolute`: 47 -> 47/60) and h9 (`successful`: 47 ->
#        49/60); round 0 must repeat theirs episode for episode.
#   w12: wipe, 20 demonstrations, --corrections all-successful, seeds 1-3. Compared on the same
#        30 scenes with b6-wipe (default `whole`: 22 -> 21/30); round 0 is checked against b6's.
# Hypotheses: round 3 above round 0 (McNemar exact p < 0.05, pooled); from a round 0 of 47/60
# and 22/30 that needs about 8 and 6 more scenes gained than lost, so failing it is expected;
# the pass is run for the decision below, not the test.
# The decision, fixed now: drc-experiment's default `--corrections` becomes `all-successful` for
# both tasks if, at round 3, t11 is not below b7 and w12 not below b6-wipe by a McNemar exact
# p < 0.05 on the same scenes (and, with t10 and c10, above round 0 from the weak start);
# otherwise the defaults stay and the reason is written down. Nothing more runs in this pass.
# All six at once; a run that fails before its first episode is started again unchanged and
# reported; every run is reported.
B=/tmp/runbin17/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin17 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections all-successful --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
mkdir -p /tmp/runs
run t11-harvest-n20-all-successful harvest 20 1 & run t11-harvest-n20-all-successful harvest 20 2 &
run t11-harvest-n20-all-successful harvest 20 3 &
run w12-wipe-n20-all-successful wipe 20 1 & run w12-wipe-n20-all-successful wipe 20 2 &
run w12-wipe-n20-all-successful wipe 20 3 & wait
touch /tmp/runs/e11.done
