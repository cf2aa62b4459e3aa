#!/usr/bin/python3
"""How often the sim's `failing` prediction in harvest's grasp phase comes true when nobody
intervenes: in every uncorrected episode (evaluations and the corrected phases' twins), each
spell of consecutive `failing` steps in `grasp` (drc-sim-replay --steps) ends either with the
jaws closing while it lasts (a grasp attempt, GRASP, during the spell or on the step after it:
the prediction came true or was acted on) or with the prediction clearing before any attempt
(the policy put it right by itself).

Usage: failing_precision.py REPLAY_BINARY RUN...   (RUN/drc.db)
"""
import collections
import sys

from sim_replay import open_stores, replay


def main():
    binary, runs = sys.argv[1], sys.argv[2:]
    counts = collections.defaultdict(collections.Counter)
    for db, con in open_stores(runs):
        labels = [l for (l,) in con.execute("SELECT DISTINCT label FROM episodes WHERE label LIKE "
                                            "'harvest-r_-eval-%' OR label LIKE 'harvest-r_-uncorrected'")]
        for label in labels:
            k = int(label.split("-")[1][1:])
            episodes = [[(st.grasp, st.phase, st.failing) for _, st in sorted(e.steps.items())]
                        for e in replay(binary, db, label).values()]
            c = counts[k]
            for steps in episodes:
                i = 0
                while i < len(steps):
                    grasp, phase, failing = steps[i]
                    if not (failing and phase == "grasp"):
                        i += 1
                        continue
                    j = i
                    while j + 1 < len(steps) and steps[j + 1][2] and steps[j + 1][1] == "grasp":
                        j += 1
                    attempt = any(s[0] for s in steps[i:j + 2])
                    c["spells"] += 1
                    c["came true" if attempt else "cleared"] += 1
                    c["spell steps"] += j - i + 1
                    i = j + 1
    print(f"## harvest: `failing` spells in `grasp` of uncorrected episodes, {len(runs)} runs\n")
    print("| round | spells | ended in a grasp attempt | cleared by the policy | mean length, s |")
    print("|---|---|---|---|---|")
    for k, c in sorted(counts.items()):
        n = c["spells"]
        print(f"| {k} | {n} | {c['came true']} ({100 * c['came true'] / n:.0f} %) | "
              f"{c['cleared']} ({100 * c['cleared'] / n:.0f} %) | {0.1 * c['spell steps'] / n:.2f} |")


if __name__ == "__main__":
    main()
