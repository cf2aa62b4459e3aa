#!/bin/bash
# A/B of drc-server before and after the hub's snapshot views and allocation-free input path
# (2026-12-23, thirteenth session): run on the idle machine, alternating, every figure printed.
#   OLD: drc-server and hub_bench built from a55f604 (/tmp/oldsrv/drc-server, /tmp/hub_bench.old)
#   NEW: this tree's build/
# Usage: bench/server/runs/hub_ab.sh > hub_ab.txt 2>&1
set -u
B=build/bench
for i in 1 2; do
  for v in old new; do
    echo "== hub_bench $v ($i)"
    if [ $v = old ]; then H=/tmp/hub_bench.old; else H=$B/server/hub_bench; fi
    $H --benchmark_min_time=1 2>/dev/null | grep '^BM_'
  done
done
for arms in 64 8; do
  for i in 1 2 3; do
    for v in old new; do
      echo "== fleet_bench --arms $arms $v ($i)"
      if [ $v = old ]; then W=(--server-wrapper /tmp/oldsrv/wrap.sh); else W=(); fi
      $B/server/fleet_bench --arms $arms --hours 0 --seconds 10 "${W[@]}" 2>&1
    done
  done
done
