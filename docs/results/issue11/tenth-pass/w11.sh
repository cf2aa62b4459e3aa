#!/bin/bash
# Tenth pass, exploratory (written 2026-12-23 15:35 UTC, after seeing t10 and w10, before c10 had
# finished and before this run started). Binaries of the commit that adds
# --corrections successful-interventions, copied to /tmp/runbin17; everything else is w10's
# command.
#
# What was measured first (speed.py on w10's stores, output w10_speed.txt): wipe's evaluation
# episodes move the executed target 3.19 mm per step at round 0 and 1.45 mm at round 3, and the
# share of steps that move it less than 1 mm grows from 19 % to 53 %; timeouts stay 15-16 of 30.
# The updates teach the policy to stand still. all-successful trains on whole successful
# episodes, whose autonomous steps (about half of them, ninth pass) include the policy's own
# stalls: the expert presses only after seeing the arm stand still for 9 s (engage_still_s).
# The demonstrations take 79 steps each, the successful corrected episodes 270-370.
#
#   w11: wipe, 5 demonstrations, --corrections successful-interventions (the held, decaying and
#        takeover steps of the successful corrected episodes of both methods, no context: the
#        steps before a press are the stall), seeds 1-3. Hypotheses: round 3 above round 0
#        (McNemar exact p < 0.05 pooled; round 0 is w9's and w10's, episode for episode) and the
#        round-3 evaluation's speed not below round 0's (3.19 mm per step). Exploratory: the mode
#        was chosen after seeing w10 on the same seeds; a result would need seeds 4-6.
B=/tmp/runbin17/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin17 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections successful-interventions --no-transfer --no-multi-arm \
     --no-ablation --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
run w11-wipe-n5-successful-interventions wipe 5 1 & run w11-wipe-n5-successful-interventions wipe 5 2 &
run w11-wipe-n5-successful-interventions wipe 5 3 & wait
touch /tmp/runs/w11.done
