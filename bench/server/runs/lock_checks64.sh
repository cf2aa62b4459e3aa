#!/bin/bash
# Issue 17 (written 2026-12-24 05:05 UTC, before its run): Abseil's lock-order checks, on by
# default in Debian's build for every absl::Mutex of every process (ours and gRPC's), turned off
# in the programs (common/lock_checks.h). Hypothesis: with them off the 64-arm input p99 falls
# (every Lock in drc-server, the arms and the console took one process-wide spin lock, which a
# preempted thread holds for everyone). A/B on the idle host, four pairs alternating at 64 arms
# and two at 8, every process of a run on the same side:
#   before: /tmp/runbin21 (fed15ee, checks on), its drc-server through a wrapper (fleet_bench
#           starts the server it was built beside, which is build/'s);
#   after:  build/ (checks off).
# Every run is reported (output: lock_checks64.txt).
BEFORE=/tmp/runbin21
AFTER=/work/main/build
cat > /tmp/old-drc-server.sh <<EOS
#!/bin/bash
shift
exec $BEFORE/server/drc-server "\$@"
EOS
chmod +x /tmp/old-drc-server.sh
run() {  # side arms pair
  echo "== $2 arms, lock-order checks $1 ($3)"
  if [ "$1" = on ]; then
    $BEFORE/bench/server/fleet_bench --arms $2 --hours 0 --seconds 10 \
        --server-wrapper /tmp/old-drc-server.sh 2>&1 | grep -E "drc:|floor:|ratio|ingest"
  else
    $AFTER/bench/server/fleet_bench --arms $2 --hours 0 --seconds 10 2>&1 \
        | grep -E "drc:|floor:|ratio|ingest"
  fi
}
echo "# $(date -u '+%F %H:%M') UTC, load: $(cut -d' ' -f1-3 /proc/loadavg)"
for pair in 1 2 3 4; do run on 64 $pair; run off 64 $pair; done
for pair in 1 2; do run on 8 $pair; run off 8 $pair; done
echo "# done $(date -u '+%F %H:%M') UTC"
