#!/bin/bash
# Twenty-seventh pass (written 2026-12-25 13:19 UTC, before r55's runs). Binaries /tmp/runbin53
# (9f55ec1; HEAD's relabelling is the same, 873d220 changed its code, not its result).
# Measured first, on the stores of r53h (seeds 1-3; its round 0 is r45h's) and r51d (38-40),
# nothing changed for it (close_lead.py -> close_lead_r53h.txt, close_lead_r51d.txt): of the 33
# takeovers of jaws the policy was commanding shut in round 0's successful corrected episodes on
# seeds 1-3, the policy's unbroken run of shut commands before the press began within 13 steps
# of it in only 6 (leads 10-33 steps; 14 of 20 on 38-40): --relabel-before-press-steps 13 left
# the policy's first closing steps, the decision the takeover undid, labelled shut in 27 of 33.
# (calibrated_wait.py -> calibrated_wait.txt: an operator who waits as long as the round's
# evaluation showed the policy's failing spells last on scenes it solved would have pressed on
# 11 of 89 twin-solved scenes in rounds 1-2 instead of 27, and on 19 of 31 twin-failed ones
# instead of 26: the spells do not separate the two; not used.)
# Changed after seeing that: N = 35 (3.5 s), which covers every round-0 lead on seeds 1-3 (the
# longest 33). Before a takeover a longer stretch changes only the policy's shut commands (its
# open ones already carry the press's opening, the pose is kept); before a DRC press it puts the
# press's offset on 35 of the policy's own poses instead of 13.
# r53's command otherwise (harvest, seeds 1-3); baseline r53h (N = 13), and r45h (neither).
# Hypotheses: I1 the DRC rate falls over rounds 0-2 (trend p < 0.05); I4 rounds 1-2 DRC operator
# steps fewer than r53h's on the same scenes (sign test p < 0.05), absolute's reported; S round
# 3 at least 0.8 and above round 0 (McNemar p < 0.05); round 3 against r53h's and r45h's
# (McNemar, reported either way); descriptive: the twins' first-attempt grasps (twin_grasps.py)
# and the leads left outside the window (close_lead.py 35). Exploratory; no default changes
# whatever it shows. If it supports I1 or I4, the same command on seeds 38-40 (r54d's) is the
# check, written down before it runs.
B=/tmp/runbin53/experiment/drc-experiment
L="--relabel-before-press-steps 35"
X="--expert regrip-by-indexing=true --expert jaws-shut-below=0.8 --expert drc-gripper-takeover-as-absolute=true --expert confirm-failing-s=1.0"
mkdir -p /tmp/runs
for s in 1 2 3; do
  $B --build-dir /tmp/runbin53 --out /tmp/runs/r55h-harvest-confirm-relabel35-s$s --seed $s \
     --task harvest --demonstrations 5 --corrections all-successful --action-frame gripper \
     --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
     $X $L > /tmp/runs/r55h-harvest-confirm-relabel35-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r55.done
