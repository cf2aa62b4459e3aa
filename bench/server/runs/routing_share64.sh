#!/bin/bash
# Issue 17 (written 2026-12-24 09:18 UTC, before its run): where the 64-arm input tail is. fleet_bench
# now prints, beside the one-way console -> drc-server -> arm latency, the share of it the server
# itself held each input (its drc_routing_latency_seconds histogram: arrival in the console
# stream's OnReadDone to the hand-off to the arm stream's write). Hypothesis: at 64 arms at least
# 99 % of inputs leave the server's own code within 100 us, so a p99 of 1.3-1.8 ms one way is in
# the gRPC I/O paths and the scheduling of the processes, not in drc's routing. Four runs at 64
# arms and two at 8, idle host, build/ of this commit; every run is reported (output
# routing_share64.txt).
B=/work/main/build/bench/server/fleet_bench
echo "# $(date -u '+%F %H:%M') UTC, load: $(cut -d' ' -f1-3 /proc/loadavg)"
for arms in 64 64 64 64 8 8; do
  echo "== $arms arms"
  $B --arms $arms --hours 0 --seconds 10 2>&1 | grep -E "drc:|floor:|ratio|own part|ingest"
done
echo "# done $(date -u '+%F %H:%M') UTC"
