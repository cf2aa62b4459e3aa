#!/usr/bin/python3
"""Corrected episodes with many presses: per corrected phase (harvest-rK-drc, -absolute), the
episodes, their operator steps, and how many of them have 10 presses or more (pedal rising
edges in the stored steps), with those episodes' steps and how many did not fully succeed.

Usage: press_counts.py RUN...   (RUN/drc.db)
"""
import collections
import sqlite3
import sys

MANY_PRESSES = 10


def main():
    for run in sys.argv[1:]:
        con = sqlite3.connect(f"file:{run}/drc.db?mode=ro", uri=True)
        phases = collections.defaultdict(collections.Counter)
        for episode, label, steps, score in con.execute(
                "SELECT episode_id, label, reported_intervention_steps, score FROM episodes "
                "WHERE label LIKE '%-drc' OR label LIKE '%-absolute'").fetchall():
            pedal = [p for (p,) in con.execute(
                "SELECT pedal FROM steps WHERE episode_id = ? ORDER BY step_index", (episode,))]
            presses = sum(1 for i, p in enumerate(pedal) if p and (i == 0 or not pedal[i - 1]))
            c = phases[label]
            c["episodes"] += 1
            c["steps"] += steps
            if presses >= MANY_PRESSES:
                c["many"] += 1
                c["many steps"] += steps
                c["many failed"] += score < 1.0
        for label, c in sorted(phases.items()):
            print(f"{run.rstrip('/').split('/')[-1]} {label}: {c['episodes']} episodes, "
                  f"{c['steps']} operator steps; {MANY_PRESSES}+ presses: {c['many']} episodes, "
                  f"{c['many steps']} steps, {c['many failed']} not a full success")


if __name__ == "__main__":
    main()
