#!/usr/bin/python3
"""Operator steps of the corrected episodes, two runs compared scene by scene.

For each round k and method (drc, absolute) it reads every episode labelled
TASK-r{k}-{method} from each seed's store, keyed by (seed, scene seed), and its intervention
steps (steps with the pedal down: held plus takeover). It prints the pooled totals of both
runs, the scenes where the candidate took fewer / more / equal steps, and a two-sided Wilcoxon
signed-rank test of the paired differences (exact, zeros dropped, ties at mid-ranks). Then
each run's DRC / absolute ratio of pooled steps and its intervention rate per round (the mean
over the corrected episodes of each one's pedal steps / steps, the report's definition).

Usage: paired_steps.py TASK BASE-STORE... -- CANDIDATE-STORE...
"""
import itertools
import sqlite3
import sys

import numpy as np


def episodes(store, label):
    con = sqlite3.connect(f"file:{store}/drc.db?mode=ro", uri=True)
    rows = con.execute(
        "select e.seed, (select count(*) from steps s where s.episode_id = e.episode_id), "
        "(select coalesce(sum(s.pedal), 0) from steps s where s.episode_id = e.episode_id) "
        "from episodes e where e.label = ?", (label,)).fetchall()
    return {seed: (n, held) for seed, n, held in rows}


def wilcoxon_exact(d):
    d = np.array([x for x in d if x != 0], dtype=float)
    n = len(d)
    if n == 0:
        return 1.0, 0
    a = np.abs(d)
    order = a.argsort()
    ranks = np.empty(n)
    i = 0
    while i < n:  # mid-ranks for ties
        j = i
        while j + 1 < n and a[order[j + 1]] == a[order[i]]:
            j += 1
        ranks[order[i:j + 1]] = (i + j) / 2 + 1
        i = j + 1
    r2 = (2 * ranks).astype(int)  # integers
    w_plus = int(r2[d > 0].sum())
    total = int(r2.sum())
    dist = np.zeros(total + 1)
    dist[0] = 1
    for r in r2:
        dist[r:] = dist[r:] + dist[:-r].copy() if r > 0 else dist
    dist /= dist.sum()
    lo = dist[:w_plus + 1].sum()
    hi = dist[w_plus:].sum()
    return min(1.0, 2 * min(lo, hi)), n


def run_table(task, stores, k, method):
    out = {}
    for i, store in enumerate(stores):
        for seed, v in episodes(store, f"{task}-r{k}-{method}").items():
            out[(i, seed)] = v
    return out


def main():
    task = sys.argv[1]
    sep = sys.argv.index("--")
    base, cand = sys.argv[2:sep], sys.argv[sep + 1:]
    assert len(base) == len(cand), "the same seeds in both runs"
    print(f"## {task}: operator steps of the corrected episodes, candidate against baseline, same scenes\n")
    print("| round | method | scenes | baseline steps | candidate steps | candidate fewer / more / equal | Wilcoxon p |")
    print("|---|---|---|---|---|---|---|")
    for k, method in itertools.product(range(3), ("drc", "absolute")):
        b, c = run_table(task, base, k, method), run_table(task, cand, k, method)
        keys = sorted(set(b) & set(c))
        if not keys:
            continue
        db = [c[x][1] - b[x][1] for x in keys]
        p, _ = wilcoxon_exact(db)
        fewer = sum(x < 0 for x in db)
        more = sum(x > 0 for x in db)
        print(f"| {k} | {method} | {len(keys)} | {sum(b[x][1] for x in keys)} | "
              f"{sum(c[x][1] for x in keys)} | {fewer} / {more} / {len(keys) - fewer - more} | {p:.3g} |")
    for name, stores in (("baseline", base), ("candidate", cand)):
        print(f"\n{name}:")
        for k in range(3):
            d, a = run_table(task, stores, k, "drc"), run_table(task, stores, k, "absolute")
            ds, as_ = sum(v[1] for v in d.values()), sum(v[1] for v in a.values())
            rates = {method: np.mean([h / n for n, h in t.values() if n]) if t else float("nan")
                     for method, t in (("drc", d), ("absolute", a))}
            ratio = ds / as_ if as_ else float("nan")
            print(f"  round {k}: DRC / absolute steps {ds} / {as_} = {ratio:.2f}; intervention rate "
                  f"DRC {rates['drc']:.3f}, absolute {rates['absolute']:.3f}")


if __name__ == "__main__":
    main()
