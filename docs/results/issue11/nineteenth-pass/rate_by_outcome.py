#!/usr/bin/python3
"""Where the intervention rate does not fall: each corrected episode's rate, split by what the
same policy did alone on the same scene (the `uncorrected` phase of its round).

Reads results.json of each run (intervention rows: `rates` and `intervention_steps_by_scene` in
scene order, the uncorrected phase's `scores_by_scene`). Prints per round and method the mean
rate and the episode count on scenes the policy alone solved (score 1), partly solved (0 < score
< 1) and failed (score 0), and the round's share of scenes the policy alone solved.

Usage: rate_by_outcome.py TASK RUN...
"""
import collections
import json
import sys


def groups(score):
    return "solved alone" if score >= 1.0 else ("failed alone" if score <= 0.0 else "partly alone")


def main():
    task, runs = sys.argv[1], sys.argv[2:]
    rates = collections.defaultdict(list)
    solved = collections.Counter()
    scenes = collections.Counter()
    for run in runs:
        for row in json.load(open(f"{run}/results.json"))["tasks"][task]["intervention"]:
            alone = row["uncorrected"]["scores_by_scene"]
            order = sorted(row["intervention_steps_by_scene"], key=int)
            assert len(order) == len(row["rates"]), run
            for scene, rate in zip(order, row["rates"]):
                rates[(row["round"], row["method"], groups(alone[scene]))].append(rate)
            if row["method"] == "drc":
                solved[row["round"]] += sum(1 for s in alone.values() if s >= 1.0)
                scenes[row["round"]] += len(alone)
    names = ["solved alone", "partly alone", "failed alone"]
    print(f"## {task}: mean intervention rate (episodes) by the policy's own outcome on the scene, "
          f"{len(runs)} runs\n")
    print("| round | solved alone | method | " + " | ".join(names) + " | all |")
    print("|---|---|---|" + "---|" * (len(names) + 1))
    for k in sorted(scenes):
        for method in ("absolute", "drc"):
            cells, every = [], []
            for g in names:
                r = rates[(k, method, g)]
                every += r
                cells.append(f"{sum(r) / len(r):.3f} ({len(r)})" if r else "-")
            cells.append(f"{sum(every) / len(every):.3f} ({len(every)})")
            print(f"| {k} | {solved[k]}/{scenes[k]} | {method} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
