#!/bin/bash
# Eighteenth pass (written and committed 2026-12-24 11:47 UTC, after u25's results, before its
# runs; this header first said 11:53 in error). Binaries
# of 7d9e687 (/tmp/runbin24; the commits since f458714, m23's binaries, change only --help text,
# comments and docs).
#
# u25 (seeds 1-3) refuted its mechanism hypothesis: with the same pretrained policy (round 0) the
# uncorrected pose did not cut DRC's operator steps (harvest 4165 -> 3903, wipe 3336 -> 3281,
# Wilcoxon p = 0.71, 0.36), so by u25.sh's rule nothing became a default. Its secondary results,
# seen after the run, suggest another effect, through the training data: harvest trains on whole
# successful corrected episodes, and the updated policies of the uncorrected runs needed fewer DRC
# steps on the same scenes (rounds 1, 2: 2226 -> 1379, 1885 -> 1054; p = 0.050, 0.001), the DRC
# intervention rate fell over the rounds (0.407, 0.296, 0.249; Jonckheere-Terpstra p = 0.0001,
# h18's p = 0.074), DRC / absolute 2.61, 1.01, 0.89. Wipe trains on absolute takeovers only, so
# its policies were the same as w18's and nothing there changed beyond the DRC episodes.
# A hypothesis found in data is checked on other data: here on seeds 13-15 against m23 (the main
# protocol by its defaults, trainer on 1 thread), with `--policy-pose uncorrected` added and
# nothing else. Round 0 and every absolute episode of round 0 must equal m23's scene by scene.
#   u27h: harvest, seeds 13-15.   u27w: wipe, seeds 13-15.
# Hypotheses (pooled over seeds 13-15, against m23h / m23w on the same scenes):
#   G1 harvest: the DRC-corrected episodes of rounds 1 and 2 take fewer operator steps than
#      m23h's, per scene (Wilcoxon signed-rank over the 60 scenes of rounds 1-2, p < 0.05).
#   G2 harvest: the DRC intervention rate falls over rounds 0-2 (Jonckheere-Terpstra, p < 0.05).
#   G3 harvest: round 3 >= 0.8 and above round 0 (McNemar exact, p < 0.05), and not below m23h's
#      round 3 by McNemar exact p < 0.05.
#   G4 wipe: the same policies as m23w's, so evaluation success equal scene by scene (a check of
#      the reasoning above; DRC steps reported, no hypothesis).
# Rule: if G1, G2 and G3 hold, drc-experiment's and drc-arm's default policy pose becomes
# `uncorrected`; otherwise it stays `measured`. Reported whatever it shows. A run that fails
# before its first episode is started again unchanged.
B=/tmp/runbin24/experiment/drc-experiment
run() {  # name task seed
  $B --build-dir /tmp/runbin24 --out /tmp/runs/$1-s$3 --seed $3 --task $2 --no-transfer \
     --no-multi-arm --no-ablation --policy-pose uncorrected > /tmp/runs/$1-s$3.out 2>&1
}
mkdir -p /tmp/runs
for s in 13 14 15; do
  run u27h-harvest-uncorrected harvest $s &
  run u27w-wipe-uncorrected wipe $s &
done
wait
touch /tmp/runs/u27.done
