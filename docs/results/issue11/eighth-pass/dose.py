#!/usr/bin/env python3
"""Round-0 success against the number of teleop demonstrations (eighth pass, issue 11).

Reads results.json of runs named <dir>/d8-<task>-n<N>-s<S> (pretraining only, --rounds 0) and,
for N = 20, the sixth/seventh pass's runs (b7-harvest-sS, b6-wipe-sS; the same command with 20
demonstrations). Prints, per task and N, the pooled full successes over seeds 1-3 with a Wilson
95 % interval, and the paired comparison with N = 20 on the same evaluation scenes (gained /
lost, McNemar exact two-sided p).

  python3 docs/results/issue11/eighth-pass/dose.py /tmp/runs docs/results/issue11/runs
"""
import json
import math
import os
import sys


def wilson(k, n, z=1.959963984540054):
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def mcnemar_exact(gained, lost):
    n = gained + lost
    if n == 0:
        return 1.0
    k = min(gained, lost)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2 ** n
    return min(1.0, 2 * tail)


def round0(path, task):
    with open(os.path.join(path, "results.json")) as f:
        success = json.load(f)["tasks"][task]["success"][0]
    return {scene: score >= 1.0 for scene, score in success["scores_by_scene"].items()}


def main():
    runs, reference = sys.argv[1], sys.argv[2]
    baseline = {"harvest": "b7-harvest-s{}", "wipe": "b6-wipe-s{}"}
    for task in ("harvest", "wipe"):
        print(f"{task}: round-0 full successes, seeds 1-3 pooled")
        print("  N   successes  Wilson 95 %     per seed   vs N=20: gained/lost  McNemar p")
        base = {}
        for s in (1, 2, 3):
            base.update({(s, k): v for k, v in round0(os.path.join(reference, baseline[task].format(s)), task).items()})
        for n in (5, 10, 20, 40, 80):
            scenes = {}
            per_seed = []
            for s in (1, 2, 3):
                path = os.path.join(reference, baseline[task].format(s)) if n == 20 else \
                    os.path.join(runs, f"d8-{task}-n{n}-s{s}")
                if not os.path.exists(os.path.join(path, "results.json")):
                    break
                r = round0(path, task)
                per_seed.append(sum(r.values()))
                scenes.update({(s, k): v for k, v in r.items()})
            if len(per_seed) < 3:
                print(f"  {n:<3} (not run)")
                continue
            k, total = sum(scenes.values()), len(scenes)
            lo, hi = wilson(k, total)
            gained = sum(1 for key, v in scenes.items() if v and not base[key])
            lost = sum(1 for key, v in scenes.items() if not v and base[key])
            versus = "" if n == 20 else f"{gained:>3} / {lost:<3}            {mcnemar_exact(gained, lost):.2g}"
            seeds = " ".join(str(x) for x in per_seed)
            print(f"  {n:<3} {k:>3}/{total:<4}   [{lo:.2f}, {hi:.2f}]    {seeds:<9}  {versus}")
        print()


if __name__ == "__main__":
    main()
