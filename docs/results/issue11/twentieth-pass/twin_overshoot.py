#!/usr/bin/python3
"""Whether the policy alone overshoots where a corrected episode's first grasp press overshoots.

A corrected episode and its uncorrected twin (the same policy on the same scene: the round's
`uncorrected` phase) are the same episode until the first press. For each corrected episode
whose first press begins in `grasp` with the fruit >= 5 mm off the jaws' centre (x, z), the
overshoot rule of nineteenth-pass/grasp_overshoot.py (the offset comes to point the other way by
more than half its size, over the press and the 2 s after it) is applied to the corrected
episode and to its twin over the same steps. Counts episodes; paired, so the two are compared by
McNemar's exact test (episodes where only one of them overshoots).

Usage: twin_overshoot.py REPLAY_BINARY RUN...   (RUN/drc.db)
"""
import collections
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores, replay  # noqa: E402


def binomial_two_sided(k, n):
    if n == 0:
        return 1.0
    probs = [math.comb(n, i) / 2.0**n for i in range(n + 1)]
    return min(1.0, sum(p for p in probs if p <= probs[k] * (1 + 1e-9)))


def overshoots(steps, first, last, e0):
    """The rule of grasp_overshoot.py on steps[first..last] (stops where the phase leaves grasp)."""
    size = math.hypot(*e0)
    ux, uz = e0[0] / size, e0[1] / size
    for j in range(first, last + 1):
        if j not in steps or steps[j].phase != "grasp":
            break
        if steps[j].x_mm * ux + steps[j].z_mm * uz < -size / 2:
            return True
    return False


def main():
    binary, runs = sys.argv[1], sys.argv[2:]
    counts = collections.defaultdict(collections.Counter)
    for db, con in open_stores(runs):
        for k in range(3):
            twins = {e.seed: e.steps for e in replay(binary, db, f"harvest-r{k}-uncorrected").values()}
            for method in ("drc", "absolute"):
                for episode, e in replay(binary, db, f"harvest-r{k}-{method}").items():
                    pedal = dict(con.execute(
                        "SELECT step_index, pedal FROM steps WHERE episode_id = ?", (episode,)))
                    pressed = [i for i in sorted(pedal) if pedal[i]]
                    if not pressed or e.seed not in twins:
                        continue
                    first = pressed[0]
                    step = e.steps.get(first)
                    if step is None or step.phase != "grasp":
                        continue
                    e0 = (step.x_mm, step.z_mm)
                    if math.hypot(*e0) < 5.0:
                        continue
                    end = first
                    while pedal.get(end + 1, 0):
                        end += 1
                    twin = twins[e.seed]
                    # The replay gives the state after each step: the same before the press.
                    before = first - 1
                    same_start = before in twin and before in e.steps and twin[before] == e.steps[before]
                    corrected = overshoots(e.steps, first, end + 20, e0)
                    alone = overshoots(twin, first, end + 20, e0)
                    c = counts[(k, method)]
                    c["episodes"] += 1
                    c["same start"] += same_start
                    c["corrected over"] += corrected
                    c["twin over"] += alone
                    c["only corrected"] += corrected and not alone
                    c["only twin"] += alone and not corrected
    print(f"## harvest: first presses begun in grasp (>= 5 mm), corrected episode and its twin, "
          f"{len(runs)} runs\n")
    print("| round | method | episodes | twin the same on the step before the press | corrected overshoots | "
          "twin overshoots | only corrected / only twin | McNemar p |")
    print("|---|---|---|---|---|---|---|---|")
    pooled = collections.defaultdict(collections.Counter)
    for (k, method), c in sorted(counts.items()):
        pooled[method].update(c)
        print(f"| {k} | {method} | {c['episodes']} | {c['same start']} | {c['corrected over']} | "
              f"{c['twin over']} | {c['only corrected']} / {c['only twin']} | "
              f"{binomial_two_sided(min(c['only corrected'], c['only twin']), c['only corrected'] + c['only twin']):.2g} |")
    for method, c in sorted(pooled.items()):
        print(f"| pooled | {method} | {c['episodes']} | {c['same start']} | {c['corrected over']} | "
              f"{c['twin over']} | {c['only corrected']} / {c['only twin']} | "
              f"{binomial_two_sided(min(c['only corrected'], c['only twin']), c['only corrected'] + c['only twin']):.2g} |")


if __name__ == "__main__":
    main()
