#!/bin/bash
# Issue 17 (written 2026-12-25 14:17 UTC, before its run). cpu_share64_rt.txt: with the view ticker, the
# store writer and housekeeping one priority below the input path (B), the 64-arm p99 under
# SCHED_FIFO 20 was 309-599 us, but durable ingest fell to 76k-80k steps/s and the flooding
# hour-equivalent took 67 s, where the drc-server before the change (A, same settings, one run)
# gave 136k steps/s and 37 s: below gRPC's threads the writer gets less CPU while they flood.
# C = B with the store writer back at the input path's priority (a build of this commit with
# writer.cc's UseRealtimePriorityBelowInput line taken out, /tmp/drc-server-C, run through
# --server-wrapper). B against C, alternating, three pairs, 64 arms, --realtime-priority 20,
# idle host: which thread the p99 gain comes from, and whether the ingest comes back.
# Output rt_writer_ab.txt.
B=/work/main/build/bench/server/fleet_bench
printf '#!/bin/bash\nshift\nexec /tmp/drc-server-C "$@"\n' > /tmp/drc-server-C-wrapper.sh
chmod +x /tmp/drc-server-C-wrapper.sh
echo "# $(date -u '+%F %H:%M') UTC, load: $(cut -d' ' -f1-3 /proc/loadavg), $(git -C /work/main log -1 --format=%h)"
for i in 1 2 3; do
  echo "== B (writer below the input path) ($i)"
  $B --arms 64 --hours 0 --seconds 10 --realtime-priority 20 2>&1 | grep -E "drc:|floor: ping-pong round trip, fleet|ingest through|queues"
  echo "== C (writer at the input path's priority) ($i)"
  $B --arms 64 --hours 0 --seconds 10 --realtime-priority 20 --server-wrapper /tmp/drc-server-C-wrapper.sh 2>&1 | grep -E "drc:|floor: ping-pong round trip, fleet|ingest through|queues"
done
echo "# done $(date -u '+%F %H:%M') UTC"
