#!/usr/bin/python3
"""How far back the policy's own gripper decision lies before the takeovers that undo it: for
every press that takes over jaws the policy was commanding shut (its commanded opening on the
step before the press below half open), the steps from the first of the policy's own
(autonomous) steps commanding them shut, in the unbroken run of such steps ending at the
press, to the press. `--relabel-before-press-steps N` relabels the N steps before a press; a
lead above N leaves the policy's first closing steps labelled shut. Per round (0-2), method and
whether the corrected episode succeeded (harvest's all-successful D_H takes only those).

Usage: close_lead.py N RUN...   (RUN/drc.db; pooled over the runs)
"""
import collections
import sqlite3
import sys

AUTONOMOUS, HELD, TAKEOVER = 1, 2, 4
PRESSED = (HELD, TAKEOVER)


def leads(store, label):
    for episode_id, score in store.execute(
            "SELECT episode_id, score FROM episodes WHERE label = ?", (label,)):
        rows = {t: (segment, opening) for t, segment, opening in store.execute(
            "SELECT step_index, segment, pa_open FROM steps WHERE episode_id = ?", (episode_id,))}
        for t in sorted(rows):
            if t == 0 or rows[t][0] not in PRESSED or rows.get(t - 1, (0,))[0] in PRESSED:
                continue
            if rows[t - 1][1] >= 0.5:
                continue
            first = t - 1
            while first - 1 in rows and rows[first - 1][0] == AUTONOMOUS and rows[first - 1][1] < 0.5:
                first -= 1
            yield score == 1.0, t - first


def main():
    window, runs = int(sys.argv[1]), sys.argv[2:]
    found = collections.defaultdict(list)
    for run in runs:
        store = sqlite3.connect(f"file:{run}/drc.db?mode=ro", uri=True)
        for rnd in (0, 1, 2):
            for method in ("drc", "absolute"):
                for solved, lead in leads(store, f"harvest-r{rnd}-{method}"):
                    found[(rnd, method, solved)].append(lead)
    print("| round | method | episode | takeovers of shut jaws | lead within N | leads, steps |")
    print("|---|---|---|---|---|---|")
    for (rnd, method, solved), lengths in sorted(found.items()):
        lengths.sort()
        print(f"| {rnd} | {method} | {'succeeded' if solved else 'failed'} | {len(lengths)} | "
              f"{sum(n <= window for n in lengths)} | {' '.join(map(str, lengths))} |")


if __name__ == "__main__":
    main()
