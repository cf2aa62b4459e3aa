#!/bin/bash
# Eighth pass, part two (fixed 2026-12-17 ~09:15 UTC, after seeing harvest N = 40 / 80 pooled
# 52/60 and 59/60, before any N < 20 ran): the dose-response below 20 demonstrations, harvest,
# same command as d8.sh. Then the learning pass: the main protocol (3 rounds, harvest's default
# corrections `absolute`, retrain from pretrained, blend 6, trainer threads 2) on seeds 1-3 with
# N = the value in {5, 10} whose pooled round-0 success here is nearest 0.225, the middle of the
# paper's pretrained 0.15-0.3 (ties: the larger N). Nothing else changes.
while [ ! -f /tmp/runs/d8.done ]; do sleep 20; done
B=/tmp/runbin14/experiment/drc-experiment
run() { # task seed N rounds
  $B --build-dir /tmp/runbin14 --out /tmp/runs/d8-$1-n$3-s$2 --seed $2 --task $1 --rounds 0 \
     --demonstrations $3 --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 \
     --trainer-threads 2 > /tmp/runs/d8-$1-n$3-s$2.out 2>&1
}
(run harvest 1 5; run harvest 3 5; run harvest 2 10) & (run harvest 2 5; run harvest 1 10; run harvest 3 10) & wait
count() { python3 -c "
import json,sys
t=0
for s in (1,2,3):
  d=json.load(open(f'/tmp/runs/d8-harvest-n$1-s{s}/results.json'))['tasks']['harvest']['success'][0]
  t+=d['full_successes'] if 'full_successes' in d else d['successes']
print(t)"; }
c5=$(count 5); c10=$(count 10)
N=$(python3 -c "a=abs($c5/60-0.225); b=abs($c10/60-0.225); print(10 if b<=a else 5)")
echo "round 0 pooled: N=5 $c5/60, N=10 $c10/60 -> learning pass N=$N" > /tmp/runs/d8b.choice
learn() { # seed
  $B --build-dir /tmp/runbin14 --out /tmp/runs/l8-harvest-n$N-s$1 --seed $1 --task harvest \
     --demonstrations $N --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 \
     --trainer-threads 2 > /tmp/runs/l8-harvest-n$N-s$1.out 2>&1
}
(learn 1; learn 3) & (learn 2) & wait
touch /tmp/runs/d8b.done
