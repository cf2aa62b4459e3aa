#!/bin/bash
# Twenty-first pass (written 2026-12-24 20:43 UTC, before its runs and before r39's results).
# Binaries /tmp/runbin39 (00fe6f6). Exploratory: regrip_keeps_settle (r39's parameter) on seeds
# no pass has run, against the default expert on the same seeds; no default changes whatever
# it shows.
#   r40d: drc-experiment's defaults (r38d's command), harvest, seeds 29-31.
#   r40k: the same with --expert regrip-keeps-settle=true.
# Round 0's demonstrations, policy, evaluation and uncorrected episodes are the same in both
# (the parameter never acts in a teleop demonstration); round 0's corrected episodes are paired
# exactly.
# Hypotheses (r39's, on fresh seeds):
#   T1 round-0 DRC operator steps fewer in r40k: fewer on more scenes than more, sign test
#      p < 0.05 (forecast_check.py);
#   T2 round-0 DRC / absolute operator steps lower in r40k than in r40d;
#   T3 DRC / absolute operator steps over rounds 0-2 lower in r40k than in r40d.
#   Also reported: absolute's steps, success and the DRC rate of both.
# A run that fails before its first episode is started again unchanged.
B=/tmp/runbin39/experiment/drc-experiment
run() {  # name seed flags...
  local name=$1 seed=$2; shift 2
  $B --build-dir /tmp/runbin39 --out /tmp/runs/$name-s$seed --seed $seed --task harvest \
     --no-transfer --no-multi-arm --no-ablation "$@" > /tmp/runs/$name-s$seed.out 2>&1
}
mkdir -p /tmp/runs
for s in 29 30 31; do
  run r40d-harvest-defaults $s &
  run r40k-harvest-defaults-regrip-keeps-settle $s --expert regrip-keeps-settle=true &
done
wait
touch /tmp/runs/r40.done
