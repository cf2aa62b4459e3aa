#!/bin/bash
# Twenty-fifth pass (written 2026-12-25 07:49 UTC, while r49 runs and before any of its results).
# Binaries /tmp/runbin49. A check on seeds no pass has run for harvest (38-40), fixed before
# r49's results so that whatever r49 shows cannot choose it: r49d's command (drc-experiment's
# defaults, the operator flags of r45, --exclude-before-press-steps 13) on seeds 38-40. Started
# when r49d's three runs have finished (this host runs six experiments at most; first written to
# wait for all of r49, changed at 08:19 before any r49 run had finished because r49h's runs,
# on two trainer threads each, run about half an hour behind), whatever r49 shows.
# Hypotheses (as r49.sh's, on these three seeds alone):
#   I1 the DRC intervention rate falls over rounds 0-2: --summarize's trend test p < 0.05;
#   S  round 3 at least 0.8 and above round 0 (McNemar p < 0.05).
# Its baseline (the same command without the exclusion on 38-40, for r49's I4) does not fit in
# this session; it is the next thing to run, with this run's round 0 as its check.
B=/tmp/runbin49/experiment/drc-experiment
E="--exclude-before-press-steps 13"
X="--expert regrip-by-indexing=true --expert jaws-shut-below=0.8 --expert drc-gripper-takeover-as-absolute=true --expert confirm-failing-s=1.0"
while pgrep -f "out /tmp/runs/r49d-" > /dev/null; do sleep 30; done
for s in 38 39 40; do
  $B --build-dir /tmp/runbin49 --out /tmp/runs/r50d-harvest-defaults-confirm-exclude-s$s \
     --seed $s --task harvest --no-transfer --no-multi-arm --no-ablation $X $E \
     > /tmp/runs/r50d-harvest-defaults-confirm-exclude-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r50.done
