# Sourced by the passes' *_check.sh scripts (bash, set -e): where the committed runs, the stores
# and the check programs are, and the paired comparison they all print.
#   R       committed runs (results.json, report.md): docs/results/issue11/runs
#   STORES  the runs' folders with their drc.db (default /tmp/runs; only the store scripts read it)
issue11=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
R=$issue11/runs
STORES=${STORES:-/tmp/runs}
steps=$issue11/twenty-first-pass/steps_check.py
forecast=$issue11/twentieth-pass/forecast_check.py

# compare_sets TASK "NAME|NEW RUNS|BASELINE RUNS"...: for each set a "## NAME" heading, the
# operator steps by round and method (steps_check.py) and the success counts and tests
# (forecast_check.py, without its H1/H2 lines), new against baseline on the same scenes.
compare_sets() {
  local task=$1 set name new base
  shift
  for set in "$@"; do
    IFS='|' read -r name new base <<< "$set"
    echo "## $name"
    python3 "$steps" "$task" "$new" "$base"
    python3 "$forecast" "$task" "$new" "$base" | grep -v "^H1\|^H2" || true
    echo
  done
}

# summary_of RUN...: drc-experiment --summarize's summary.md for the runs pooled, on stdout
# (the binary is $experiment, which the caller sets). rate_table and success_table read a
# summary.md on stdin and print its intervention-rate-by-round and success-by-round tables.
summary_of() {
  local out
  out=$(mktemp -d)
  "$experiment" --summarize "$@" --out "$out" > /dev/null
  cat "$out/summary.md"
  rm -rf "$out"
}
rate_table() { sed -n '/^| method | mean rate by round/,/^$/p'; }
success_table() { sed -n '/^| round | full successes/,/^$/p'; }
