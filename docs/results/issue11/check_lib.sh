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

# compare_rounds TASK "NEW RUNS" "BASELINE RUNS": compare_sets's comparison for one set, with
# the operator steps of rounds 0-2 and their rounds 1-2 sum (steps_check.py).
compare_rounds() {
  python3 "$steps" "$1" "$2" "$3" 0,1,2
  python3 "$steps" "$1" "$2" "$3" 1,2 | grep "^rounds 1,2"
  python3 "$forecast" "$1" "$2" "$3" | grep -v "^H1\|^H2" || true
}

# compare_rounds_sets TASK "NEW RUNS" "NAME|BASELINE RUNS"...: for each baseline a "## NAME"
# heading and compare_rounds of the new runs against it, then a blank line.
compare_rounds_sets() {
  local task=$1 new=$2 set name base
  shift 2
  for set in "$@"; do
    IFS='|' read -r name base <<< "$set"
    echo "## $name"
    compare_rounds "$task" "$new" "$base"
    echo
  done
}

# relabelled_counts STORE...: per run, the steps each update relabelled before presses (the
# trainer's log line, logs/drc-policy.log).
relabelled_counts() {
  local run
  for run in "$@"; do
    echo "$(basename "$run"): $(grep -o "corrections: [0-9]* steps relabelled" \
      "$run/logs/drc-policy.log" | grep -o "[0-9]*" | tr '\n' ' ')"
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
# summary_tables RUN...: the success and rate tables of the runs pooled (one summary_of).
summary_tables() {
  local summary
  summary=$(mktemp)
  summary_of "$@" > "$summary"
  success_table < "$summary"
  rate_table < "$summary"
  rm -f "$summary"
}
