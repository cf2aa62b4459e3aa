#!/bin/bash
# Issue 17 (written 2026-12-25 14:27 UTC, before its run). cpu_share64_rt.sh's set again on the code as it
# now stands (c338ae7: the view ticker and housekeeping one priority below the input path, the
# store writer back at it, after rt_writer_ab.txt), every run with --realtime-priority 20: five
# 64-arm and three 8-arm latency runs alternating, then one 64-arm run with an hour-equivalent.
# Idle host, build/ of this commit. Output cpu_share64_rt_final.txt.
B=/work/main/build/bench/server/fleet_bench
echo "# $(date -u '+%F %H:%M') UTC, load: $(cut -d' ' -f1-3 /proc/loadavg), $(git -C /work/main log -1 --format=%h)"
for arms in 64 8 64 8 64 8 64 64; do
  echo "== $arms arms"
  $B --arms $arms --hours 0 --seconds 10 --realtime-priority 20 2>&1 | grep -E "scheduling|drc:|floor:|ratio|own part|queues|CPU|ingest"
done
echo "== 64 arms, one hour-equivalent"
$B --arms 64 --hours 1 --seconds 10 --realtime-priority 20 2>&1 | grep -v "^fleet_bench:"
echo "# done $(date -u '+%F %H:%M') UTC"
