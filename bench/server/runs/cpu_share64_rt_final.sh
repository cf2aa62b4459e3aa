#!/bin/bash
# Issue 17 (written 2026-12-25 14:27 UTC, before its run). cpu_share64_rt.sh's set again on the code as it
# now stands (c338ae7: the view ticker and housekeeping one priority below the input path, the
# store writer back at it, after rt_writer_ab.txt), every run with --realtime-priority 20: five
# 64-arm and three 8-arm latency runs alternating, then one 64-arm run with an hour-equivalent.
# Idle host, build/ of this commit. Output cpu_share64_rt_final.txt.
# The commands are cpu_share64_rt.sh's, run as they stand there.
exec "$(dirname "$0")/cpu_share64_rt.sh"
