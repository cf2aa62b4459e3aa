#!/bin/bash
# Issue 17 (written 2026-12-25 14:00 UTC, before its run). rt_below_ab.txt: with the bulk threads one
# priority below the input path (B) the 64-arm p99 under SCHED_FIFO 20 was 322-382 us against
# 564-688 us at the input path's priority (A), but B's p99.9 was 1.8-9.1 ms (maxima to 17.5 ms)
# against A's 1.6-4.4. Suspect: the heap trim (housekeeping, every second, 3-9 ms mean) holds
# malloc's arena locks; below the input path gRPC's pollers preempt it while it holds them, and
# every allocating thread then waits for it (inversion). B with and without the trim
# (--server-arg=--heap-trim-period-s=0), alternating, three pairs, 64 arms, --realtime-priority 20,
# idle host. Output rt_below_trim.txt.
B=/work/main/build/bench/server/fleet_bench
echo "# $(date -u '+%F %H:%M') UTC, load: $(cut -d' ' -f1-3 /proc/loadavg), $(git -C /work/main log -1 --format=%h)"
for i in 1 2 3; do
  echo "== B, heap trim every second ($i)"
  $B --arms 64 --hours 0 --seconds 10 --realtime-priority 20 2>&1 | grep -E "drc:|floor:|ratio|own part|CPU"
  echo "== B, no heap trim ($i)"
  $B --arms 64 --hours 0 --seconds 10 --realtime-priority 20 --server-arg=--heap-trim-period-s=0 2>&1 | grep -E "drc:|floor:|ratio|own part|CPU"
done
echo "# done $(date -u '+%F %H:%M') UTC"
