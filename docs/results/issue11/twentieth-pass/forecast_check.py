#!/usr/bin/python3
"""The r34 hypotheses (r34.sh) from the runs' results.json: H1 round 0's DRC operator steps
scene by scene against a baseline run set, H2 DRC / absolute operator steps over rounds 0-2,
C1 round 3 against round 0, and round 3 against the baseline's, every count pooled over seeds.

Usage: forecast_check.py TASK "NEW_RUN..." "BASELINE_RUN..."  (run directories, space-separated,
in the same seed order). C2 (the rate trend) is the Jonckheere-Terpstra test of
`drc-experiment --summarize`.
"""
import json
import math
import sys


def binomial_two_sided(k, n):
    """Exact two-sided p of k successes in n fair trials (sign test, McNemar exact)."""
    if n == 0:
        return 1.0
    probs = [math.comb(n, i) / 2.0**n for i in range(n + 1)]
    return min(1.0, sum(p for p in probs if p <= probs[k] * (1 + 1e-9)))


def paired_sign(before, after):
    """"fewer on F, more on M, equal on E; sign test p = P": `after` against `before`, paired by
    key (both maps have the same keys)."""
    fewer = sum(1 for k in before if after[k] < before[k])
    more = sum(1 for k in before if after[k] > before[k])
    return (f"fewer on {fewer}, more on {more}, equal on {len(before) - fewer - more}; sign test "
            f"p = {binomial_two_sided(min(fewer, more), fewer + more):.2g}")


def drc_absolute_rounds(steps_of):
    """"r0 D/A = x, r1 ..., r2 ...; rounds 0-2 D/A = x", where steps_of(round, method) gives the
    operator steps of that round's corrected phase."""
    cells, total = [], {"drc": 0, "absolute": 0}
    for round_ in range(3):
        steps = {method: steps_of(round_, method) for method in ("drc", "absolute")}
        for method in steps:
            total[method] += steps[method]
        cells.append(f"r{round_} {steps['drc']}/{steps['absolute']} = "
                     f"{steps['drc'] / max(1, steps['absolute']):.2f}")
    return (f"{', '.join(cells)}; rounds 0-2 {total['drc']}/{total['absolute']} = "
            f"{total['drc'] / max(1, total['absolute']):.2f}")


def load(run, task):
    return json.load(open(f"{run}/results.json"))["tasks"][task]


def by_scene(rows, label_start, field):
    """{scene: value} of the first row whose label starts with label_start."""
    for row in rows:
        if row["label"].startswith(label_start):
            return row[field]
    raise KeyError(label_start)


def pooled(runs, task, section, label_start, field):
    out = {}
    for i, run in enumerate(runs):
        for scene, value in by_scene(load(run, task)[section], label_start, field).items():
            out[(i, scene)] = value
    return out


def compare_successes(name, a, b):
    """Full successes of two paired score maps and McNemar exact."""
    gained = sum(1 for k in a if a[k] < 1.0 <= b[k])
    lost = sum(1 for k in a if b[k] < 1.0 <= a[k])
    sa = sum(1 for v in a.values() if v >= 1.0)
    sb = sum(1 for v in b.values() if v >= 1.0)
    print(f"{name}: {sa}/{len(a)} -> {sb}/{len(b)}, gained {gained} / lost {lost}, "
          f"McNemar exact p = {binomial_two_sided(min(gained, lost), gained + lost):.2g}")


def main():
    task = sys.argv[1]
    new, base = sys.argv[2].split(), sys.argv[3].split()
    r = f"{task}-r"
    eval0_new = pooled(new, task, "success", f"{r}0-eval", "scores_by_scene")
    eval0_base = pooled(base, task, "success", f"{r}0-eval", "scores_by_scene")
    print(f"round 0 evaluation the same scene by scene as the baseline's: {eval0_new == eval0_base}")
    for method in ("drc", "absolute"):
        a = pooled(base, task, "intervention", f"{r}0-{method}", "intervention_steps_by_scene")
        b = pooled(new, task, "intervention", f"{r}0-{method}", "intervention_steps_by_scene")
        print(f"H1 round 0 {method} operator steps, baseline -> new: {sum(a.values())} -> "
              f"{sum(b.values())} over {len(a)} scenes; {paired_sign(a, b)}")
    for label, runs in (("new", new), ("baseline", base)):
        def steps_of(round_, method, runs=runs):
            return sum(pooled(runs, task, "intervention", f"{r}{round_}-{method}",
                              "intervention_steps_by_scene").values())
        print(f"H2 {label}: DRC / absolute operator steps {drc_absolute_rounds(steps_of)}")
    for label, runs in (("new", new), ("baseline", base)):
        compare_successes(f"C1 {label}: round 0 -> round 3 full successes",
                          pooled(runs, task, "success", f"{r}0-eval", "scores_by_scene"),
                          pooled(runs, task, "success", f"{r}3-eval", "scores_by_scene"))
    compare_successes("round 3, baseline -> new",
                      pooled(base, task, "success", f"{r}3-eval", "scores_by_scene"),
                      pooled(new, task, "success", f"{r}3-eval", "scores_by_scene"))


if __name__ == "__main__":
    main()
