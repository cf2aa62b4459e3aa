#!/usr/bin/python3
"""What a relabelling window of N steps does to the gripper labels of harvest's D_H (the
successful corrected episodes of rounds 0-2, both methods; written after r55's results): for
each takeover press, the policy's own steps among the N before it (stopping at an earlier
press, as the trainer does) whose commanded opening the press's first executed opening puts on
the other side of half open, split into those in the unbroken run of such steps ending at the
press (the decision the takeover undid) and those before it (earlier commands, separated from
the press by steps already on the press's side); and by direction (shut -> open, open -> shut).

Usage: relabel_flips.py N RUN...   (RUN/drc.db; pooled over the runs)
"""
import collections
import sqlite3
import sys

AUTONOMOUS, HELD, TAKEOVER = 1, 2, 4
PRESSED = (HELD, TAKEOVER)


def flips(store, label, window, counts):
    for episode_id, score in store.execute(
            "SELECT episode_id, score FROM episodes WHERE label = ?", (label,)):
        if score != 1.0:
            continue
        rows = {t: (segment, opening, executed) for t, segment, opening, executed in store.execute(
            "SELECT step_index, segment, pa_open, ea_open FROM steps WHERE episode_id = ?",
            (episode_id,))}
        for t in sorted(rows):
            if rows[t][0] != TAKEOVER or rows.get(t - 1, (0,))[0] in PRESSED:
                continue
            target_open = rows[t][2] >= 0.5
            in_run = True
            for c in range(t - 1, max(-1, t - window - 1), -1):
                if c not in rows or rows[c][0] in PRESSED:
                    break
                if rows[c][0] != AUTONOMOUS:
                    continue
                own_open = rows[c][1] >= 0.5
                if own_open == target_open:
                    in_run = False
                    continue
                where = "the run ending at the press" if in_run else "before that run"
                direction = "shut -> open" if target_open else "open -> shut"
                counts[(where, direction)] += 1


def main():
    window, runs = int(sys.argv[1]), sys.argv[2:]
    counts = collections.Counter()
    for run in runs:
        store = sqlite3.connect(f"file:{run}/drc.db?mode=ro", uri=True)
        for rnd in (0, 1, 2):
            for method in ("drc", "absolute"):
                flips(store, f"harvest-r{rnd}-{method}", window, counts)
    print(f"N = {window}:")
    for (where, direction), n in sorted(counts.items()):
        print(f"  {direction}, {where}: {n}")


if __name__ == "__main__":
    main()
