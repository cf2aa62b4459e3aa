#!/bin/bash
# Tenth pass (written 2026-12-23 14:05 UTC, before any of these runs started and before the
# binaries existed). Binaries of the commit that adds --corrections all-successful, copied to
# /tmp/runbin16; everything else is the ninth pass's command (l9, c9, w9), nothing changed.
#
# Why: the eighth pass's ablation (a8) found that whole successful DRC episodes teach the most
# of six modes from a weak start (32/60 after one update, round 0 20/60), and the ninth pass
# found the loop on them too little to reach 0.8 (l9 36/60, c9 38/60 at round 3), with a
# corrected episode's teaching content small. `successful` throws away the absolute-corrected
# episodes that succeeded (16-27 of 30 per round in l9, c9 and w9), which are whole, consistent
# episodes from the same expert too. `all-successful` keeps the successful corrected episodes
# of both methods: about twice the D_H episodes per round from the same operator time.
#
#   t10: harvest, 5 demonstrations, --corrections all-successful, seeds 1-3. Hypotheses:
#        round 3 above round 0 (McNemar exact p < 0.05, pooled), and above l9's round 3 (36/60)
#        on the same 60 scenes (round 0 is l9's, episode for episode).
#   w10: wipe, 5 demonstrations, --corrections all-successful, seeds 1-3. Hypothesis: round 3
#        above round 0 (p < 0.05); compared with w9 (round 3 3/30) on the same 30 scenes.
# The rule for one more slot (fixed now): if t10 meets both hypotheses and its round 3 is at
# least 42/60 (6 scenes above l9's), run t10's configuration on seeds 4-6 (c10, the independent
# check); otherwise, if w10's round 3 is above its round 0 at p < 0.05, run w10 on seeds 4-6;
# otherwise nothing more runs in this pass.
# All six at once (two cores; the lockstep clock makes each run repeat whatever the load). A run
# that fails before its first episode is started again unchanged and reported; every run is
# reported.
B=/tmp/runbin16/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin16 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections all-successful --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
mkdir -p /tmp/runs
run t10-harvest-n5-all-successful harvest 5 1 & run t10-harvest-n5-all-successful harvest 5 2 &
run t10-harvest-n5-all-successful harvest 5 3 &
run w10-wipe-n5-all-successful wipe 5 1 & run w10-wipe-n5-all-successful wipe 5 2 &
run w10-wipe-n5-all-successful wipe 5 3 & wait
touch /tmp/runs/t10.done
