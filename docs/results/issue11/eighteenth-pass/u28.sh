#!/bin/bash
# Eighteenth pass (written 2026-12-24 12:05 UTC, before its runs; it waits for u27 to finish).
# Binaries of bc40c26 (/tmp/runbin28; drc-experiment --expert is new there, nothing else that a
# run does changed since 7d9e687). Exploratory, seeds 1-3.
#
# Measured first (regrip_chains.py, this pass): in round 0, 84 % of harvest's DRC pedal steps
# and 50 % of absolute's are re-grip churn: the correction the policy needs exceeds the handle's
# 45 mm range, and each 0.2 s re-grip under an absolute press hands the arm back to the policy,
# which takes back what the press gained. The range was set "inside the arm's 5 cm offset cap",
# a property of DRC's safety limit, not of the device; the paper's operator used an 8-DoF
# cable-driven master manipulator "designed for high-DoF spatial dexterous manipulation", whose
# workspace covers the task's. 0.15 m is taken as a forearm's comfortable reach around the grip
# with the elbow resting, the same for every method; the arm's own 5 cm cap on a DRC offset is
# unchanged (beyond it the offset clamps and the expert's escalation rule applies).
#
# Runs: h18's and w18's commands with `--expert handle-range-m=0.15` and nothing else.
#   u28h: harvest, seeds 1-3.   u28w: wipe, seeds 1-3.
# The demonstrations are made with the same handle, so the pretrained policies differ from
# h18's / w18's: comparisons are on the same scenes, not the same policies.
# Hypotheses (pooled over seeds 1-3):
#   K1 round 0: pedal steps in churning chains (regrip_chains.py) below 10 % of each method's
#      pedal steps on harvest (h18: DRC 90 %, absolute 51 %).
#   K2 harvest round 0: DRC / absolute operator steps below 1.
#   K3 on each task round 3 >= 0.8 and above round 0 (McNemar exact, p < 0.05), and not below
#      h18's / w18's round 3 by McNemar exact p < 0.05.
#   K4 on each task the DRC intervention rate falls over rounds 0-2 (Jonckheere-Terpstra,
#      p < 0.05).
# Rule: exploratory. No default changes in this pass whatever it shows: a change of the operator
# model would first be checked on fresh seeds. Reported whatever it shows. A run that fails
# before its first episode is started again unchanged.
while [ ! -f /tmp/runs/u27.done ]; do sleep 20; done
B=/tmp/runbin28/experiment/drc-experiment
run() {  # name task corrections seed
  $B --build-dir /tmp/runbin28 --out /tmp/runs/$1-s$4 --seed $4 --task $2 --demonstrations 5 \
     --corrections $3 --action-frame gripper --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 --expert handle-range-m=0.15 \
     > /tmp/runs/$1-s$4.out 2>&1
}
mkdir -p /tmp/runs
for s in 1 2 3; do
  run u28h-harvest-range150 harvest all-successful $s &
  run u28w-wipe-range150 wipe absolute $s &
done
wait
touch /tmp/runs/u28.done
