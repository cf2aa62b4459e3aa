#!/bin/bash
# Fourteenth pass (written 2026-12-24 01:47 UTC, before these runs started; the commit says 01:48). Both are the
# next steps the thirteenth pass named, fixed here before either runs.
#
#   w17 (exploratory, seeds 1-3): w15's command (wipe, 5 demonstrations, the sample box,
#   --corrections absolute) with --corrections-per-round 20 instead of 10: twice the takeovers
#   per round. Binaries of this commit in /tmp/runbin19 (w15's 49a1774 plus the issue-17 server
#   changes and the new flag); its round 0 must repeat w15's round 0 episode for episode (the
#   same demonstrations, pretraining and evaluation scenes), which checks that nothing else
#   changed. The first 10 scenes of each round's corrections are w15's (ExpertScenes nests).
#   Why: w16 fitted w15's takeovers more closely (2.6-3.9 mm) without more success, and 8 of
#   round 3's 19 failures erase nothing: what the takeovers cover may limit wipe, not how
#   closely they are learned. Twice as many takeovers cover twice as many failing states.
#   Hypotheses (pooled over seeds 1-3, McNemar exact on the paired scenes): round 3 above round
#   0 (p < 0.05); round 3 above w15's round 3 (13/30) (p < 0.05); round 3 >= 0.8 (the goal).
#   Reported beside them: the intervention rate per round, and the takeover steps each update
#   trained on.
#
#   w15d (the third seed set, seeds 7-9): w15's command and binaries (49a1774, /tmp/runbin18)
#   unchanged. Hypothesis: round 3 above round 0 (p < 0.05). If it holds (three seed sets),
#   docs/policy.md names `absolute` as the selection for wipe from a weak start; if not, it
#   does not.
#
# Every run is reported.
run() {  # binaries name seed extra...
  local bin=$1 name=$2 seed=$3; shift 3
  /tmp/$bin/experiment/drc-experiment --build-dir /tmp/$bin --out /tmp/runs/$name-s$seed \
     --seed $seed --task wipe --demonstrations 5 --corrections absolute --no-transfer \
     --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 "$@" \
     > /tmp/runs/$name-s$seed.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do
  run runbin19 w17-wipe-n5-absolute-box-c20 $s --corrections-per-round 20 &
done
for s in 7 8 9; do run runbin18 w15d-wipe-n5-absolute-box $s & done
wait
touch /tmp/runs/e17.done
