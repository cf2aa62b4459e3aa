#!/usr/bin/python3
"""What the presses of the successful corrected episodes (harvest's all-successful D_H) of round 0
are, and what the policy did in the N steps before each (written after r52 had started, when its
first updates' logs showed 13, 0 and 26 steps relabelled): per press, whether it is a DRC press
(held) or a takeover, how many of the policy's own (autonomous) steps precede it within N (the
stretch stops at an earlier press, as the trainer's relabelling does), the policy's commanded
opening on the last step before it and the opening the press executed first.

Usage: press_kinds.py N RUN...   (RUN/drc.db)
"""
import collections
import sqlite3
import sys

AUTONOMOUS, HELD, TAKEOVER = 1, 2, 4
PRESSED = (HELD, TAKEOVER)


def presses(store, label):
    for episode_id, score in store.execute(
            "SELECT episode_id, score FROM episodes WHERE label = ?", (label,)):
        if score != 1.0:
            continue
        rows = {t: (segment, pa_open, ea_open) for t, segment, pa_open, ea_open in store.execute(
            "SELECT step_index, segment, pa_open, ea_open FROM steps WHERE episode_id = ?",
            (episode_id,))}
        for t, (segment, _, ea_open) in sorted(rows.items()):
            if segment in PRESSED and rows.get(t - 1, (0,))[0] not in PRESSED and t > 0:
                yield rows, t, segment, ea_open


def count(store, window):
    c = collections.Counter()
    for method in ("drc", "absolute"):
        for rows, t, segment, first_opening in presses(store, f"harvest-r0-{method}"):
            kind = "held" if segment == HELD else "takeover"
            c[f"{method} {kind} presses"] += 1
            for u in range(t - 1, max(-1, t - window - 1), -1):
                if rows[u][0] in PRESSED:
                    break
                c[f"{method} autonomous steps before {kind} presses"] += rows[u][0] == AUTONOMOUS
            shut_then_open = rows[t - 1][1] < 0.5 <= first_opening
            c[f"{method} {kind} presses reopening jaws the policy had commanded shut"] += shut_then_open
    return c


if __name__ == "__main__":
    window, runs = int(sys.argv[1]), sys.argv[2:]
    pooled = collections.Counter()
    for run in runs:
        store = sqlite3.connect(f"file:{run}/drc.db?mode=ro", uri=True)
        c = count(store, window)
        pooled.update(c)
        print(run.rstrip("/").split("/")[-1] + ": " + "; ".join(f"{k} {v}" for k, v in sorted(c.items())))
    print("pooled:")
    for k, v in sorted(pooled.items()):
        print(f"  {k} {v}")
