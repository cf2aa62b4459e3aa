#!/bin/bash
# Issue 17 (written 2026-12-25 15:03 UTC, before its run). cpu_share64_rt_final.sh's set once more on the
# same code and host (it gave at 14:27: 64 arms p99 411-517 us, 8 arms p99 251-265 us, p99.9
# 0.53, 1.07, 2.20 ms), to see how the 8-arm p99.9 varies between sittings; reported whatever
# it shows, beside the first. Idle host after CI, build/ of this commit.
# Output cpu_share64_rt_final2.txt.
# The commands are cpu_share64_rt.sh's, run as they stand there.
exec "$(dirname "$0")/cpu_share64_rt.sh"
