#!/bin/bash
# Nineteenth pass (written 2026-12-24 16:09 UTC, before its runs). Binaries of 3deb8a9
# (/tmp/runbin32). Seeds 1-3, harvest only. Exploratory: a test of the mechanism, not a change.
#
# r30h/r31h: in `grasp` the DRC offset and the policy close the same error together and
# overshoot (61/70 DRC episodes with a grasp press against 2/72 absolute on seeds 1-3). If that
# is two controllers adding up, a hand that moves the offset in more slowly (the expert's
# hand_gain_per_s 1.0 instead of 2.5: time constant 1 s instead of 0.4 s) leaves the policy time
# to close its part before the offset does, and should overshoot less.
# Runs: h18's command (as r30h) with `--expert gain=1.0` added.   r33h: harvest, seeds 1-3.
# Round 0's pretrained policy and scenes are r30h's (demonstrations are teleop; the hand gain
# changes them too, so check first whether round 0's evaluation equals r30h's; if not, round 0 is
# compared by scene only).
# Hypotheses (pooled over seeds 1-3, against r30h):
#   E1 fewer DRC episodes with an overshooting grasp press, rounds 0-2 pooled (grasp_overshoot.py;
#      Fisher exact p < 0.05 against r30h's 61/70);
#   E2 round-0 DRC / absolute operator steps below r30h's.
# Not adopted whatever it shows (a person's hand gain is not to be set by its result); reported.
B=/tmp/runbin32/experiment/drc-experiment
run() {  # name seed
  $B --build-dir /tmp/runbin32 --out /tmp/runs/$1-s$2 --seed $2 --task harvest --demonstrations 5 \
     --corrections all-successful --action-frame gripper --no-transfer --no-multi-arm \
     --no-ablation --chunk-blend-steps 6 --trainer-threads 2 --expert gain=1.0 > /tmp/runs/$1-s$2.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do
  run r33h-harvest-gain1 $s &
done
wait
touch /tmp/runs/r33.done
