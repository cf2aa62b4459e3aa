#!/usr/bin/env python3
"""Issue 11, sixth pass: two sets of drc-experiment runs compared on the same scenes.

For each task and round, pooled over the seeds given: full successes / trials of each set with
a Wilson 95 % interval, the scenes one set succeeded on and the other did not, and McNemar's
exact two-sided p (the binomial test on those discordant scenes). Within each set, round R
against round 0 the same way. Then how many of the scenes the baseline's last round gained over its round 0 the candidate's
round 0 also gained (do the two fix the same failures?). Then the intervention steps of the corrected episodes, DRC and
absolute, per round, with their ratio.

Usage: compare.py TASK BASELINE_RUN [...] -- CANDIDATE_RUN [...]
       (runs in seed order, e.g. /tmp/runs/h3-s{1,2,3} -- /tmp/runs/b6-harvest-s{1,2,3})
Reads only each run's results.json.
"""
import json
import math
import os
import sys


def wilson(successes, trials, z=1.959964):
    if trials == 0:
        return (0.0, 1.0)
    p = successes / trials
    d = 1 + z * z / trials
    centre = (p + z * z / (2 * trials)) / d
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / d
    return (max(0.0, centre - half), min(1.0, centre + half))


def mcnemar_exact(b, c):
    """Two-sided exact p for b scenes won by one side and c by the other."""
    n = b + c
    if n == 0:
        return 1.0
    k = min(b, c)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2 ** n
    return min(1.0, 2 * tail)


def load(run, task):
    with open(os.path.join(run, "results.json")) as f:
        return json.load(f)["tasks"][task]


def eval_outcomes(task_results):
    """round -> {scene: full success?}"""
    out = {}
    for entry in task_results["success"]:
        out[entry["round"]] = {s: score >= 1.0 for s, score in entry["scores_by_scene"].items()}
    return out


def pooled(runs, task):
    rounds = {}
    steps = {}
    for run in runs:
        t = load(run, task)
        for r, scenes in eval_outcomes(t).items():
            rounds.setdefault(r, {}).update({(run, s): ok for s, ok in scenes.items()})
        for entry in t["intervention"]:
            key = (entry["round"], entry["method"])
            steps[key] = steps.get(key, 0) + entry["intervention_steps"]
    return rounds, steps


def fmt(successes, trials):
    lo, hi = wilson(successes, trials)
    return f"{successes}/{trials} [{lo:.2f}, {hi:.2f}]"


def paired(a, b):
    """a, b: {scene: ok} on the same scenes -> (b wins, a wins, p)."""
    common = sorted(set(a) & set(b))
    b_wins = sum(1 for s in common if b[s] and not a[s])
    a_wins = sum(1 for s in common if a[s] and not b[s])
    return b_wins, a_wins, mcnemar_exact(b_wins, a_wins)


def main():
    args = sys.argv[1:]
    if len(args) < 4 or "--" not in args:
        sys.exit(__doc__)
    task = args[0]
    split = args.index("--")
    base_runs, cand_runs = args[1:split], args[split + 1:]
    if len(base_runs) != len(cand_runs):
        sys.exit("give as many candidate runs as baseline runs, in the same seed order")
    base, base_steps = pooled(base_runs, task)
    cand, cand_steps = pooled(cand_runs, task)
    # Re-key the candidate's scenes by the baseline run of the same seed, so they pair.
    rekey = dict(zip(cand_runs, base_runs))
    cand = {r: {(rekey[run], s): ok for (run, s), ok in scenes.items()} for r, scenes in cand.items()}

    print(f"## {task}: success on the same scenes, pooled over {len(base_runs)} seeds\n")
    print("| round | baseline | candidate | candidate gained / lost | McNemar p |")
    print("|---|---|---|---|---|")
    for r in sorted(set(base) & set(cand)):
        a, b = base[r], cand[r]
        gained, lost, p = paired(a, b)
        print(f"| {r} | {fmt(sum(a.values()), len(a))} | {fmt(sum(b.values()), len(b))} "
              f"| {gained} / {lost} | {p:.3f} |")
    for name, rounds in (("baseline", base), ("candidate", cand)):
        print(f"\n{name}, each round against its round 0 (same scenes):")
        for r in sorted(rounds):
            if r == 0:
                continue
            gained, lost, p = paired(rounds[0], rounds[r])
            print(f"  round {r}: gained {gained}, lost {lost}, McNemar p = {p:.3f}")
    last = max(set(base) & set(cand))
    updates = {k for k, ok in base[last].items() if ok and not base[0][k]}
    execution = {k for k, ok in cand[0].items() if ok and not base[0][k]}
    print(f"\nscenes the baseline's round {last} gained over its round 0: {len(updates)}; "
          f"the candidate's round 0 gained over the baseline's: {len(execution)}; "
          f"in both: {len(updates & execution)} (of {sum(not ok for ok in base[0].values())} "
          f"baseline round-0 failures)")
    print(f"\n## {task}: intervention steps of the corrected episodes (pooled)\n")
    print("| round | baseline DRC / absolute | ratio | candidate DRC / absolute | ratio |")
    print("|---|---|---|---|---|")
    for r in sorted({k[0] for k in base_steps} | {k[0] for k in cand_steps}):
        cells = []
        for steps in (base_steps, cand_steps):
            d, a = steps.get((r, "drc"), 0), steps.get((r, "absolute"), 0)
            cells.append(f"{d} / {a} | {d / a:.2f}" if a else f"{d} / {a} | -")
        print(f"| {r} | {cells[0]} | {cells[1]} |")


if __name__ == "__main__":
    main()
