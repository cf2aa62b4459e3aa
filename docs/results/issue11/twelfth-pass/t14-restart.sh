#!/bin/bash
# Twelfth pass: t14 started again unchanged (written 2026-12-23 21:50 UTC). The first t14 runs
# (e14.sh) were stopped at 21:33 during round-3 training on a progress estimate that proved far
# too long (the nine runs beside them finished by 21:41); their stores are kept in
# /tmp/runs/t14-stopped/sS. The same command, binaries and seeds: the lockstep clock makes
# rounds 0-2 repeat episode for episode (checked against the stopped runs), and this run
# finishes round 3. e14.sh's hypotheses apply unchanged.
B=/tmp/runbin18/experiment/drc-experiment
run() {  # name task demonstrations seed
  $B --build-dir /tmp/runbin18 --out /tmp/runs/$1-s$4 --seed $4 --task $2 \
     --demonstrations $3 --corrections all-successful --no-transfer --no-multi-arm --no-ablation \
     --chunk-blend-steps 6 --trainer-threads 2 > /tmp/runs/$1-s$4.out 2>&1
}
for s in 1 2 3; do run t14-harvest-n20-all-successful-box harvest 20 $s & done
wait
touch /tmp/runs/t14.done
