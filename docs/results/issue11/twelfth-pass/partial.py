#!/usr/bin/env python3
"""Issue 11, twelfth pass: success per round read from the stores of runs that did not finish
(no results.json), paired by scene with a baseline's stores.

For each round's evaluation episodes (label TASK-rR-eval-*), pooled over the runs given: full
successes (score 1) / trials with a Wilson 95 % interval; against the baseline's same round on
the same scenes (the episode's scene seed), the scenes gained and lost and McNemar's exact p.

Usage: partial.py TASK RUN [...] -- BASELINE_RUN [...]   (runs in seed order)
"""
import math
import sqlite3
import sys


def wilson(k, n, z=1.959964):
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def mcnemar(b, c):
    n = b + c
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(0, min(b, c) + 1)) / 2 ** n
    return min(1.0, 2 * tail)


def outcomes(run, task, rnd):
    db = sqlite3.connect(f"file:{run}/drc.db?mode=ro", uri=True)
    rows = db.execute("select seed, score from episodes where label like ? and ended = 1",
                      (f"{task}-r{rnd}-eval-%",)).fetchall()
    return {(run, seed): score >= 1.0 for seed, score in rows}


task = sys.argv[1]
split = sys.argv.index('--') if '--' in sys.argv else len(sys.argv)
runs, baseline = sys.argv[2:split], sys.argv[split + 1:]
print(f"{task}: {' '.join(runs)}" + (f"\n  baseline: {' '.join(baseline)}" if baseline else ""))


def pooled(run_list, rnd):
    """Scene (run's position, scene seed) -> full success, for one round."""
    out = {}
    for i, run in enumerate(run_list):
        out.update({(i, seed): ok for (_, seed), ok in outcomes(run, task, rnd).items()})
    return out


def paired(a, b):
    """Scenes in both; those a succeeded on and b did not, and the other way."""
    both = [key for key in a if key in b]
    return (both, sum(a[k] and not b[k] for k in both), sum(b[k] and not a[k] for k in both))


round0 = pooled(runs, 0)
for rnd in range(4):
    mine = pooled(runs, rnd)
    if not mine:
        continue
    k, n = sum(mine.values()), len(mine)
    lo, hi = wilson(k, n)
    line = f"  round {rnd}: {k}/{n} [{lo:.2f}, {hi:.2f}]"
    if rnd > 0:
        _, gained, lost = paired(mine, round0)
        line += f"; against its round 0 {gained} / {lost}, p = {mcnemar(gained, lost):.3g}"
    if baseline:
        theirs = pooled(baseline, rnd)
        both, gained, lost = paired(mine, theirs)
        kb = sum(theirs[key] for key in both)
        line += (f"; baseline {kb}/{len(both)} on the same scenes, gained {gained} / lost {lost}, "
                 f"McNemar p = {mcnemar(gained, lost):.3g}")
    print(line)
