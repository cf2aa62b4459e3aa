#!/bin/bash
# Issue 17 (written 2026-12-25 14:06 UTC, before its run). The Done-when set of cpu_share64.sh, every run
# with --realtime-priority 20 (SCHED_FIFO for every process's input path, as a latency-minded
# deployment runs drc-server and drc-arm), on drc-server with its bulk threads one priority below
# the input path (rt_below_ab.txt: 64-arm p99 322-382 us against 564-774 us without that;
# rt_below_trim.txt: the heap trim is not what sets the p99.9). Five 64-arm and three 8-arm
# latency runs alternating, then one 64-arm run with an hour-equivalent. Idle host, build/ of
# this commit. Output cpu_share64_rt.txt.
B=/work/main/build/bench/server/fleet_bench
echo "# $(date -u '+%F %H:%M') UTC, load: $(cut -d' ' -f1-3 /proc/loadavg), $(git -C /work/main log -1 --format=%h)"
for arms in 64 8 64 8 64 8 64 64; do
  echo "== $arms arms"
  $B --arms $arms --hours 0 --seconds 10 --realtime-priority 20 2>&1 | grep -E "scheduling|drc:|floor:|ratio|own part|queues|CPU|ingest"
done
echo "== 64 arms, one hour-equivalent"
$B --arms 64 --hours 1 --seconds 10 --realtime-priority 20 2>&1 | grep -v "^fleet_bench:"
echo "# done $(date -u '+%F %H:%M') UTC"
