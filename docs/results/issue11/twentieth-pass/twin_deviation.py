#!/usr/bin/python3
"""How far a DRC press moves the arm from where the policy alone took it, against the offset.

A corrected episode and its uncorrected twin (the round's `uncorrected` phase: the same policy on
the same scene) are the same episode until the first press. Over the first press of each
DRC-corrected episode and the 3 s from its start (30 steps), at each step where the applied
offset is at least 3 mm: the measured gripper position's difference from the twin's, along the
offset, divided by the offset's size. An offset that shifted the arm and nothing else gives 1; a
policy that works against the shift, less; a policy that re-plans from the shifted arm and so
takes the shift in again at each new chunk (targets predicted relative to the gripper), more.
Prints, per round and pooled over the runs, the median and quartiles over presses of each
press's largest ratio.

Usage: twin_deviation.py RUN...   (RUN/drc.db)
"""
import collections
import math
import sqlite3
import statistics
import sys

WINDOW_STEPS = 30
MIN_OFFSET_M = 0.003


def largest_ratio(corrected, twin, first):
    best = None
    for j in range(first, first + WINDOW_STEPS):
        if j not in corrected or j not in twin:
            break
        position, offset = corrected[j][0:3], corrected[j][3:6]
        size = math.sqrt(sum(x * x for x in offset))
        if size < MIN_OFFSET_M:
            continue
        deviation = sum((position[t] - twin[j][t]) * offset[t] / size for t in range(3))
        best = deviation / size if best is None else max(best, deviation / size)
    return best


def main():
    ratios = collections.defaultdict(list)
    for run in sys.argv[1:]:
        con = sqlite3.connect(f"file:{run}/drc.db?mode=ro", uri=True)
        steps = lambda eid, cols: {i: r for i, *r in con.execute(
            f"SELECT step_index, {cols} FROM steps WHERE episode_id = ?", (eid,))}
        for k in range(3):
            twins = dict(con.execute("SELECT seed, episode_id FROM episodes WHERE label = ?",
                                     (f"harvest-r{k}-uncorrected",)))
            for eid, seed in con.execute("SELECT episode_id, seed FROM episodes WHERE label = ?",
                                         (f"harvest-r{k}-drc",)).fetchall():
                if seed not in twins:
                    continue
                corrected = steps(eid, "gp_x, gp_y, gp_z, off_dx, off_dy, off_dz, pedal")
                pressed = [i for i in sorted(corrected) if corrected[i][6]]
                if not pressed:
                    continue
                ratio = largest_ratio(corrected, steps(twins[seed], "gp_x, gp_y, gp_z"), pressed[0])
                if ratio is not None:
                    ratios[k].append(ratio)
    print(f"## harvest: first DRC presses, the arm's largest deviation from its twin along the "
          f"offset / the offset (3 s from the press), {len(sys.argv) - 1} runs\n")
    print("| round | presses | median | quartiles | presses above 1.5 |")
    print("|---|---|---|---|---|")
    for k in sorted(ratios) + ["pooled"]:
        r = ratios[k] if k != "pooled" else [x for v in ratios.values() for x in v]
        q = statistics.quantiles(r, n=4)
        print(f"| {k} | {len(r)} | {statistics.median(r):.2f} | {q[0]:.2f}, {q[2]:.2f} | "
              f"{sum(1 for x in r if x > 1.5)} |")


if __name__ == "__main__":
    main()
