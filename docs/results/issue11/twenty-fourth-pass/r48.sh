#!/bin/bash
# Twenty-fourth pass, wipe once more on fresh seeds (written 2026-12-25 05:44 UTC, after r47's
# results, before r48's runs). Binaries /tmp/runbin45. With the confirmation the wipe DRC rate
# fell over rounds 0-2 on seeds 1-3 (r45w) and 32-34 (r46w; trend p = 5e-05, 0.00025), and
# without it on 32-34 it did not (r47w, p = 0.39). r48 runs both commands on seeds 35-37, which
# no pass has run: r48c (r46's command, confirm-failing-s=1.0) and r48b (r47's, without it).
# Nothing is changed for it; exploratory. Hypotheses, pooled over the three seeds:
#   I1 r48c's DRC intervention rate falls over rounds 0-2 (--summarize's trend test p < 0.05,
#      and each round's mean below the round before);
#   S  r48c's round 3 at least 0.8 and above round 0 (McNemar p < 0.05);
#   also reported: the same for r48b, round 0's operator steps and round 3 of r48c against
#   r48b on the same scenes.
B=/tmp/runbin45/experiment/drc-experiment
mkdir -p /tmp/runs
for s in 35 36 37; do
  for part in c b; do
    X="--expert regrip-by-indexing=true"
    name=r48b-wipe-regrip-by-indexing-s$s
    if [ $part = c ]; then
      X="$X --expert confirm-failing-s=1.0"
      name=r48c-wipe-regrip-by-indexing-confirm-s$s
    fi
    $B --build-dir /tmp/runbin45 --out /tmp/runs/$name --seed $s \
       --task wipe --demonstrations 5 --corrections absolute --action-frame gripper \
       --no-transfer --no-multi-arm --no-ablation --chunk-blend-steps 6 --trainer-threads 2 \
       $X > /tmp/runs/$name.out 2>&1 &
  done
done
wait
touch /tmp/runs/r48.done
