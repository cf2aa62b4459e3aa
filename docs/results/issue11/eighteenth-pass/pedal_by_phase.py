#!/usr/bin/python3
"""Pedal-held simulated seconds per task phase, DRC against absolute, summed over runs.

Reads each run's results.json (the intervention rows' pedal_held_sim_s_by_phase, the expert's
own account) and prints, per round, the seconds per phase of each method and their ratio.

Usage: pedal_by_phase.py TASK RUN...
"""
import collections
import json
import sys


def main():
    task, runs = sys.argv[1], sys.argv[2:]
    held = collections.defaultdict(collections.Counter)
    for run in runs:
        for row in json.load(open(f"{run}/results.json"))["tasks"][task]["intervention"]:
            for phase, seconds in row.get("pedal_held_sim_s_by_phase", {}).items():
                held[(row["round"], row["method"])][phase or "between episodes"] += seconds
    phases = sorted({p for c in held.values() for p in c})
    print(f"## {task}: pedal held, simulated s per phase, {len(runs)} runs summed (DRC / absolute)\n")
    print("| round | " + " | ".join(phases) + " |")
    print("|---|" + "---|" * len(phases))
    for k in sorted({k for k, _ in held}):
        d, a = held[(k, "drc")], held[(k, "absolute")]
        cells = [f"{d[p]:.0f} / {a[p]:.0f}" + (f" ({d[p] / a[p]:.1f})" if a[p] else "") for p in phases]
        print(f"| {k} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
