#!/bin/bash
# Twenty-fifth pass (written 2026-12-25 09:25 UTC, after r49's and r50's results). Binaries
# /tmp/runbin49. r50's baseline: r45d's command (drc-experiment's defaults and the operator flags
# of r45, without the exclusion) on harvest seeds 38-40. Its round 0 must equal r50's scene by
# scene. Tests, r50 against r51 on the same scenes (as r49's I4 and S): rounds 1-2 DRC and
# absolute operator steps (sign test), round 3 (McNemar), and r51's own I1 and S.
# Started beside the session's last CI run; if it has not finished when the session ends it is
# reported as not finished.
B=/tmp/runbin49/experiment/drc-experiment
X="--expert regrip-by-indexing=true --expert jaws-shut-below=0.8 --expert drc-gripper-takeover-as-absolute=true --expert confirm-failing-s=1.0"
for s in 38 39 40; do
  $B --build-dir /tmp/runbin49 --out /tmp/runs/r51d-harvest-defaults-confirm-s$s \
     --seed $s --task harvest --no-transfer --no-multi-arm --no-ablation $X \
     > /tmp/runs/r51d-harvest-defaults-confirm-s$s.out 2>&1 &
done
wait
touch /tmp/runs/r51.done
