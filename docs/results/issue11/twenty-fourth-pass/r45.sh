#!/bin/bash
# Twenty-fourth pass (written 2026-12-25 04:12 UTC, before r45's runs). Binaries /tmp/runbin45.
# Measured first, on the stores of r44h (harvest, seeds 1-3) and r42w (wipe, seeds 1-3), nothing
# changed for it (twin_presses.py and failing_spells.py, outputs beside this script): the DRC
# intervention rate does not fall over the rounds because most operator steps of rounds 1-2 go
# to scenes the policy solves alone. r44h rounds 1-2: the uncorrected twin succeeds on 45 of 60
# scenes; the absolute operator still pressed on 36 of those 45 (1090 of its 1536 operator
# steps) and the drc operator on 36 (1347 of 2026). r42w round 1: 25 of 30 twins succeed, and
# 15 of them were pressed under either method. What presses: the sim's `failing` prediction,
# at the first view of it (plus the reaction delay). In the twins of rounds 1-2 it comes in
# short spells on the scenes the policy solves (harvest: 26 of the 37 such scenes with a spell
# never had one of 1 s; wipe: 20 of the 47 had none at all, 17 of the other 27 none of 1 s)
# and in long ones on the scenes it fails (harvest: 27-545 steps but for one of 14; wipe:
# 103-519).
# Changed after seeing that (operator model only; off by default, so every earlier run
# reproduces): --expert confirm-failing-s=1.0: the expert presses for a predicted failure only
# once every view has predicted it for 1 s without a break ("about a second", as
# escalate_after_s: long enough to see the arm is not putting it right itself). Exploratory;
# no default changes whatever it shows.
#   r45h: r44h's command (harvest, seeds 1-3) + confirm-failing-s=1.0; baseline r44h.
#   r45w: r42w's command (wipe, seeds 1-3) + confirm-failing-s=1.0; baseline r42w.
#   r45d: r44d's command (harvest, drc-experiment's defaults, seeds 26-28) + it; baseline r44d.
# Teleop ignores the parameter, so each run's round-0 policy and evaluation must equal its
# baseline's scene by scene (a check); the corrected sessions differ from the first press on.
# Hypotheses (sign, McNemar and trend tests exact or as drc-experiment --summarize gives them):
#   I1 the DRC intervention rate falls over rounds 0-2: --summarize's trend test p < 0.05, per
#      task, pooled over the task's runs (harvest: r45h and r45d; wipe: r45w);
#   I2 round-0 operator steps fewer than the baseline's on the same scenes, sign test
#      p < 0.05, for DRC and for absolute, per task;
#   I3 round-0 DRC / absolute operator steps below 1, DRC fewer on more scenes than more
#      (sign test p < 0.05), per task;
#   S  round 3 at least 0.8 and above round 0 (McNemar p < 0.05) pooled per task, and round 3
#      against the baseline's round 3 on the same scenes (McNemar; reported either way).
#   Also: twin_presses.py on r45 against the baselines (presses on scenes the twin solves).
# A run that fails before its first episode is started again unchanged.
# `r45.sh` starts r45h and r45w (six experiments, this host's most), then r45d when r45w ends;
# `r45.sh d` starts r45d only.
PART=${1:-all}
B=/tmp/runbin45/experiment/drc-experiment
C="--expert confirm-failing-s=1.0"
mkdir -p /tmp/runs
run_d() {
  for s in 26 27 28; do
    $B --build-dir /tmp/runbin45 --out /tmp/runs/r45d-harvest-defaults-jaws-takeover-confirm-s$s \
       --seed $s --task harvest --no-transfer --no-multi-arm --no-ablation \
       --expert regrip-by-indexing=true --expert jaws-shut-below=0.8 \
       --expert drc-gripper-takeover-as-absolute=true $C \
       > /tmp/runs/r45d-harvest-defaults-jaws-takeover-confirm-s$s.out 2>&1 &
  done
}
if [ "$PART" = d ]; then run_d; wait; touch /tmp/runs/r45-d.done; exit 0; fi
for s in 1 2 3; do
  $B --build-dir /tmp/runbin45 --out /tmp/runs/r45h-harvest-jaws-takeover-confirm-s$s --seed $s \
     --task harvest --demonstrations 5 --corrections all-successful --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     --expert regrip-by-indexing=true --expert jaws-shut-below=0.8 \
     --expert drc-gripper-takeover-as-absolute=true $C \
     > /tmp/runs/r45h-harvest-jaws-takeover-confirm-s$s.out 2>&1 &
done
for s in 1 2 3; do
  $B --build-dir /tmp/runbin45 --out /tmp/runs/r45w-wipe-regrip-by-indexing-confirm-s$s --seed $s \
     --task wipe --demonstrations 5 --corrections absolute --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     --expert regrip-by-indexing=true $C > /tmp/runs/r45w-wipe-regrip-by-indexing-confirm-s$s.out 2>&1 &
done
while pgrep -f "out /tmp/runs/r45w-" > /dev/null; do sleep 20; done
run_d
wait
touch /tmp/runs/r45.done
