#!/bin/bash
# Issue 17 (written 2026-12-25 13:44 UTC, before its run): right after cpu_share64.sh's sitting
# of 13:34 (cpu_share64_xmas_pm.txt: 8 arms within both goals in 3 of 3 runs, 64 arms p99
# 1.12-1.65 ms in 6, none within 1 ms), the 64-arm run with and without --realtime-priority 20
# (SCHED_FIFO for every process's input path), alternating, four pairs, as rt64.txt did on the
# night of 2026-12-24 (p99 1.03, 0.82, 1.25, 0.83 ms against 1.10, 1.52, 1.46, 1.57 ms).
# Idle host, build/ of this commit. Output rt64_pm.txt.
B=/work/main/build/bench/server/fleet_bench
echo "# $(date -u '+%F %H:%M') UTC, load: $(cut -d' ' -f1-3 /proc/loadavg), $(git -C /work/main log -1 --format=%h)"
for i in 1 2 3 4; do
  for rt in 20 0; do
    echo "== 64 arms realtime $rt ($i)"
    $B --arms 64 --hours 0 --seconds 10 --realtime-priority $rt 2>&1 | grep -E "scheduling|drc:|floor:|ratio"
  done
done
echo "# done $(date -u '+%F %H:%M') UTC"
