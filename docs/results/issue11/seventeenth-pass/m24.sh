#!/bin/bash
# Seventeenth pass (written 2026-12-24 10:10 UTC, before its runs). Binaries of f458714
# (/tmp/runbin23). The whole main job as deploy/demo.sh runs it, by drc-experiment's defaults
# (ablation, transfer to the unseen fruits and one expert on three arms included), one task per
# process so that both fit the session, on seed 16, which no pass has run.
#
# Why: m23 checked the rounds; this checks that the user's main job runs whole with the new
# defaults and gives, from the same round-0 policy and paired scenes, the ablation of which
# correction data teaches under the current protocol (5 demonstrations, gripper frame). One
# seed: read as a per-mode count with its interval, not as a pooled result. Reported whatever it
# shows; nothing depends on it. If the session ends before a run finishes, that is said.
B=/tmp/runbin23/experiment/drc-experiment
mkdir -p /tmp/runs
$B --build-dir /tmp/runbin23 --out /tmp/runs/m24-harvest-s16 --seed 16 --task harvest \
   > /tmp/runs/m24-harvest-s16.out 2>&1 &
$B --build-dir /tmp/runbin23 --out /tmp/runs/m24-wipe-s16 --seed 16 --task wipe \
   > /tmp/runs/m24-wipe-s16.out 2>&1 &
wait
touch /tmp/runs/m24.done
