#!/usr/bin/python3
"""Where the operator's presses go, from the stores: each corrected session's episode (drc,
absolute) beside the same policy's uncorrected twin on the same scene, per round. Counts the
scenes, those the twin solves alone (full success), those pressed at all, those pressed although
the twin solves them, and the operator steps (pedal down) in all and on the scenes the twin
solves.

Usage: twin_presses.py TASK RUN...   (RUN/drc.db; pooled over the runs)
"""
import collections
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores  # noqa: E402


def main():
    task, runs = sys.argv[1], sys.argv[2:]
    counts = collections.defaultdict(collections.Counter)
    for _, con in open_stores(runs):
        episodes = {}
        for label, seed, score, pressed in con.execute(
                "SELECT label, seed, score, (SELECT COUNT(*) FROM steps s WHERE "
                "s.episode_id = e.episode_id AND s.pedal = 1) FROM episodes e WHERE ended = 1"):
            episodes[(label, seed)] = (score >= 1.0, pressed)
        for (label, seed), (_, pressed) in episodes.items():
            parts = label.split("-")  # TASK-rK-METHOD
            if len(parts) != 3 or parts[0] != task or parts[2] not in ("drc", "absolute"):
                continue
            twin_solves = episodes[(f"{task}-{parts[1]}-uncorrected", seed)][0]
            c = counts[(int(parts[1][1:]), parts[2])]
            c["scenes"] += 1
            c["twin solves"] += twin_solves
            c["pressed"] += pressed > 0
            c["pressed, twin solves"] += pressed > 0 and twin_solves
            c["steps"] += pressed
            c["steps, twin solves"] += pressed if twin_solves else 0
    print(f"## {task}: corrected sessions beside their uncorrected twins, {len(runs)} runs\n")
    print("| round | method | scenes | twin solves | pressed | pressed, twin solves | "
          "operator steps | of them where the twin solves |")
    print("|---|---|---|---|---|---|---|---|")
    for (k, method), c in sorted(counts.items()):
        print(f"| {k} | {method} | {c['scenes']} | {c['twin solves']} | {c['pressed']} | "
              f"{c['pressed, twin solves']} | {c['steps']} | {c['steps, twin solves']} |")


if __name__ == "__main__":
    main()
