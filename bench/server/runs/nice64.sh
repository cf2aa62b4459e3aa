#!/bin/bash
# Issue 17 (written 2026-12-24 02:30 UTC, before its run): is the 64-arm tail at normal
# scheduling the fair scheduler's treatment of drc-server, the one process on the input path
# that is busy all the time (every arm's telemetry, steps and commits)? Under CFS a busy
# thread's virtual runtime is ahead of the mostly-sleeping arms', so an input that wakes it can
# wait for the running arm's slice. drc-server at nice -10 (weight about 9.3 times the
# default; a deployment's systemd Nice=-10) against nice 0, three pairs alternating, idle host.
# Hypothesis: p99 lower at nice -10 in every pair, and within 1 ms.
W=/tmp/drc-nice-10.sh
printf '#!/bin/sh\nexec nice -n -10 "$@"\n' > $W && chmod +x $W
B=build/bench/server/fleet_bench
for i in 1 2 3; do
  echo "== 64 arms, drc-server nice 0 ($i)"; $B --arms 64 --hours 0 --seconds 10
  echo "== 64 arms, drc-server nice -10 ($i)"; $B --arms 64 --hours 0 --seconds 10 --server-wrapper $W
done
