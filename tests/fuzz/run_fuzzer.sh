#!/usr/bin/env bash
# Runs one libFuzzer binary for a bounded time from the seeds it writes itself, and fails on a
# crash, a sanitizer report, a broken property (drc::fuzz::Violated), a leak or a slow input.
# Usage: run_fuzzer.sh FUZZER SECONDS. A failing input is kept as $DRC_FUZZ_ARTIFACTS/crash-*
# (default: the current directory); replay it with `FUZZER crash-<hash>`. One summary line per run
# ("NAME: N inputs in S s, findings: 0") is appended to $DRC_FUZZ_ARTIFACTS/fuzz-summary.txt.
set -euo pipefail
fuzzer=$1
seconds=$2
artifacts=${DRC_FUZZ_ARTIFACTS:-$PWD}
corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT

"$fuzzer" -drc_write_seeds="$corpus"
# -seed fixes the sequence of inputs (how far a run gets in its time depends on the machine);
# -timeout: an input that takes over 10 s is a hang; -rss_limit_mb bounds memory. Exit status
# non-zero on any finding.
log="$corpus.log"
status=0
"$fuzzer" -seed=1 -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" "$corpus" 2>&1 | tee "$log" || status=$?
inputs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
echo "$(basename "$fuzzer"): ${inputs:-?} inputs in $seconds s, findings: $([[ $status -eq 0 ]] && echo 0 || echo "1 (exit $status)")" \
  | tee -a "$artifacts/fuzz-summary.txt"
rm -f "$log"
exit "$status"
