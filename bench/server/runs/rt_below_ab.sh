#!/bin/bash
# Issue 17 (written 2026-12-25 13:53 UTC, before its run). rt64_pm.txt: under SCHED_FIFO 20 the
# floor's p99 with the 64-arm fleet streaming is 0.35-0.47 ms, drc's 0.82-1.21 ms. During such a
# run drc-server's threads at SCHED_FIFO 20 were gRPC's two pollers (21.5 % of one core) and five
# of drc's own (12.2 %: the view ticker, the store writer, housekeeping and the rest, all at the
# input path's priority, so a poller woken by an input waits for whichever of them holds a core).
# The change: the view ticker, the store writer and housekeeping run one priority below the
# input path (common::UseRealtimePriorityBelowInput; still above every fair thread).
# A/B, alternating, four pairs, 64 arms, --realtime-priority 20: B = build/ of this commit, A = the
# drc-server of the commit before (/tmp/drc-server-A, run through --server-wrapper). Idle host.
# Output rt_below_ab.txt.
B=/work/main/build/bench/server/fleet_bench
printf '#!/bin/bash\nshift\nexec /tmp/drc-server-A "$@"\n' > /tmp/drc-server-A-wrapper.sh
chmod +x /tmp/drc-server-A-wrapper.sh
echo "# $(date -u '+%F %H:%M') UTC, load: $(cut -d' ' -f1-3 /proc/loadavg), $(git -C /work/main log -1 --format=%h)"
for i in 1 2 3 4; do
  echo "== B (bulk threads below the input path) ($i)"
  $B --arms 64 --hours 0 --seconds 10 --realtime-priority 20 2>&1 | grep -E "drc:|floor:|ratio|own part|CPU"
  echo "== A (every thread at the input path's priority) ($i)"
  $B --arms 64 --hours 0 --seconds 10 --realtime-priority 20 --server-wrapper /tmp/drc-server-A-wrapper.sh 2>&1 | grep -E "drc:|floor:|ratio|own part|CPU"
done
echo "# done $(date -u '+%F %H:%M') UTC"
