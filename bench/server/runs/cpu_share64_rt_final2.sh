#!/bin/bash
# Issue 17 (written 2026-12-25 15:03 UTC, before its run). cpu_share64_rt_final.sh's set once more on the
# same code and host (it gave at 14:27: 64 arms p99 411-517 us, 8 arms p99 251-265 us, p99.9
# 0.53, 1.07, 2.20 ms), to see how the 8-arm p99.9 varies between sittings; reported whatever
# it shows, beside the first. Idle host after CI, build/ of this commit.
# Output cpu_share64_rt_final2.txt.
B=/work/main/build/bench/server/fleet_bench
echo "# $(date -u '+%F %H:%M') UTC, load: $(cut -d' ' -f1-3 /proc/loadavg), $(git -C /work/main log -1 --format=%h)"
for arms in 64 8 64 8 64 8 64 64; do
  echo "== $arms arms"
  $B --arms $arms --hours 0 --seconds 10 --realtime-priority 20 2>&1 | grep -E "scheduling|drc:|floor:|ratio|own part|queues|CPU|ingest"
done
echo "== 64 arms, one hour-equivalent"
$B --arms 64 --hours 1 --seconds 10 --realtime-priority 20 2>&1 | grep -v "^fleet_bench:"
echo "# done $(date -u '+%F %H:%M') UTC"
