#!/bin/bash
# Twentieth pass (written 2026-12-24 19:25 UTC, before its runs). Binaries /tmp/runbin37
# (c4eb8ab). Exploratory: r37's expert parameter checked on seeds no pass has run, against the
# default expert on the same seeds; no default changes whatever it shows.
#   r38d: drc-experiment's defaults (r32's command), harvest, seeds 26-28.
#   r38c: the same with --expert drc-counts-policy-motion=true.
# Round 0's policy, evaluation and absolute episodes are the same in both (the parameter acts
# only under drc presses near a hanging fruit); round 0's DRC episodes are paired exactly.
# Hypotheses (r37's on seeds 1-3: P2 held, P1 and P3 failed):
#   Q1 round-0 DRC first grasp presses overshooting (twin_overshoot.py) fewer in r38c than in
#      r38d (Fisher exact p < 0.05);
#   Q2 round-0 DRC operator steps fewer in r38c: fewer on more scenes than more, sign test
#      p < 0.05 (forecast_check.py);
#   Q3 DRC / absolute operator steps over rounds 0-2 lower in r38c than in r38d.
#   Also reported: success and the DRC rate of both.
# A run that fails before its first episode is started again unchanged.
B=/tmp/runbin37/experiment/drc-experiment
run() {  # name seed flags...
  local name=$1 seed=$2; shift 2
  $B --build-dir /tmp/runbin37 --out /tmp/runs/$name-s$seed --seed $seed --task harvest \
     --no-transfer --no-multi-arm --no-ablation "$@" > /tmp/runs/$name-s$seed.out 2>&1
}
mkdir -p /tmp/runs
for s in 26 27 28; do
  run r38d-harvest-defaults $s &
  run r38c-harvest-defaults-counts-policy-motion $s --expert drc-counts-policy-motion=true &
done
wait
touch /tmp/runs/r38.done
