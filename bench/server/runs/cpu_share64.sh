#!/bin/bash
# Issue 17 (written 2026-12-24 15:12 UTC, before its run [the header first said 15:16]; this session's host, a fresh 2-core VM).
# Two 64-arm runs at the start of the session (15:08, while fleet_bench gained its CPU line,
# code f05d92f + that line) gave one-way p99 717 and 526 us, where the previous session's host gave
# 1.10-1.52 ms with the same routing code (routing_share64.txt): the figure moves with the host.
# This run repeats the whole Done-when set on this host, every run reported (output
# cpu_share64.txt): five 64-arm and three 8-arm latency runs alternating (10 s each, with the
# CPU each party used), then one 64-arm run with an hour-equivalent (server RSS after warm-up
# and after the hour). Idle host, build/ of this commit.
B=/work/main/build/bench/server/fleet_bench
echo "# $(date -u '+%F %H:%M') UTC, load: $(cut -d' ' -f1-3 /proc/loadavg), $(git -C /work/main log -1 --format=%h)"
for arms in 64 8 64 8 64 8 64 64; do
  echo "== $arms arms"
  $B --arms $arms --hours 0 --seconds 10 2>&1 | grep -E "drc:|floor:|ratio|own part|queues|CPU|ingest"
done
echo "== 64 arms, one hour-equivalent"
$B --arms 64 --hours 1 --seconds 10 2>&1 | grep -v "^fleet_bench:"
echo "# done $(date -u '+%F %H:%M') UTC"
