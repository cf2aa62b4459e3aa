#!/bin/bash
# Twenty-sixth pass (written 2026-12-25 11:43 UTC, after r53's results). Binaries /tmp/runbin53.
# r53 (seeds 1-3, --relabel-before-press-steps 13 on r45h's command): round 3 48/60 against
# r45h's 46/60 on the same scenes (7 gained / 5 lost, p = 0.77) and r49h's (the exclusion)
# 36/60 (p = 0.012); the DRC rate 0.145 -> 0.144 -> 0.102 (trend p = 0.18); absolute's rounds
# 1-2 operator steps 1248 -> 1034 against r45h (p = 0.029), DRC's 1359 -> 1139 (p = 0.6).
# The same choice, unchanged, on fresh seeds with drc-experiment's defaults: r51's command (r45d's)
# on harvest seeds 38-40 + --relabel-before-press-steps 13; baselines r51 (without it) and r50
# (the exclusion). Round 0 must equal r51's scene by scene.
# Hypotheses (as r53's): I1 the DRC rate falls over rounds 0-2 (trend p < 0.05); I4 rounds 1-2
# DRC operator steps fewer than r51's on the same scenes (sign test p < 0.05), absolute's
# reported; S round 3 at least 0.8 and above round 0 (McNemar p < 0.05); round 3 against r51's
# and r50's (McNemar, reported either way). Started beside the session's last CI run; if it has
# not finished when the session ends it is reported as not finished.
B=/tmp/runbin53/experiment/drc-experiment
L="--relabel-before-press-steps 13"
X="--expert regrip-by-indexing=true --expert jaws-shut-below=0.8 --expert drc-gripper-takeover-as-absolute=true --expert confirm-failing-s=1.0"
for s in 38 39 40; do
  $B --build-dir /tmp/runbin53 --out /tmp/runs/r54d-harvest-defaults-confirm-relabel-s$s \
     --seed $s --task harvest --no-transfer --no-multi-arm --no-ablation $X $L \
     > /tmp/runs/r54d-harvest-defaults-confirm-relabel-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r54.done
