#!/usr/bin/env python3
"""Issue 11, twelfth pass: success per round read from the stores of runs that did not finish
(no results.json), paired by scene with a baseline's stores.

For each round's evaluation episodes (label TASK-rR-eval-*), pooled over the runs given: full
successes (score 1) / trials with a Wilson 95 % interval; against the baseline's same round on
the same scenes (the episode's scene seed), the scenes gained and lost and McNemar's exact p.

Usage: partial.py TASK RUN [...] -- BASELINE_RUN [...]   (runs in seed order)
"""
import os
import sqlite3
import sys

# The interval, the exact test and the count's format are compare.py's (sixth pass).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "sixth-pass"))
from compare import fmt, paired  # noqa: E402


def outcomes(run, task, rnd):
    db = sqlite3.connect(f"file:{run}/drc.db?mode=ro", uri=True)
    rows = db.execute("select seed, score from episodes where label like ? and ended = 1",
                      (f"{task}-r{rnd}-eval-%",)).fetchall()
    return {seed: score >= 1.0 for seed, score in rows}


task = sys.argv[1]
split = sys.argv.index('--') if '--' in sys.argv else len(sys.argv)
runs, baseline = sys.argv[2:split], sys.argv[split + 1:]
print(f"{task}: {' '.join(runs)}" + (f"\n  baseline: {' '.join(baseline)}" if baseline else ""))


def pooled(run_list, rnd):
    """Scene (run's position, scene seed) -> full success, for one round."""
    out = {}
    for i, run in enumerate(run_list):
        out.update({(i, seed): ok for seed, ok in outcomes(run, task, rnd).items()})
    return out


round0 = pooled(runs, 0)
for rnd in range(4):
    mine = pooled(runs, rnd)
    if not mine:
        continue
    line = f"  round {rnd}: {fmt(sum(mine.values()), len(mine))}"
    if rnd > 0:
        gained, lost, p = paired(round0, mine)
        line += f"; against its round 0 {gained} / {lost}, p = {p:.3g}"
    if baseline:
        theirs = pooled(baseline, rnd)
        both = set(mine) & set(theirs)
        gained, lost, p = paired(theirs, mine)
        line += (f"; baseline {sum(theirs[k] for k in both)}/{len(both)} on the same scenes, "
                 f"gained {gained} / lost {lost}, McNemar p = {p:.3g}")
    print(line)
