#!/bin/bash
# Issue 17 (written 2026-12-25 01:20 UTC, before its run): drc-server's RSS read idle to idle. fleet_bench
# now reads the RSS after warm-up once the store writer has drained and a heap trim has passed,
# as it reads it after each hour-equivalent (until 2026-12-25 the warm-up reading was taken the
# moment the ingest ended, with up to 38 MiB of steps still in the heap, and the hour's 2 s
# later: cpu_share64_night.txt's 58.9 -> 30.6 MiB). Two hour-equivalents each for 64 and 8
# arms, so the second hour shows whether anything grows after the first. Idle host, build/ of
# this commit. Output rss_idle.txt.
B=/work/main/build/bench/server/fleet_bench
echo "# $(date -u '+%F %H:%M') UTC, load: $(cut -d' ' -f1-3 /proc/loadavg), $(git -C /work/main log -1 --format=%h)"
for arms in 64 8; do
  echo "== $arms arms, two hour-equivalents"
  $B --arms $arms --hours 2 --seconds 5 2>&1 | grep -E "RSS|queues|ingest"
done
echo "# done $(date -u '+%F %H:%M') UTC"
