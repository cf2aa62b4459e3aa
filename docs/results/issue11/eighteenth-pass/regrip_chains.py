#!/usr/bin/python3
"""Where the corrected episodes' operator steps go: re-grip chains.

A press is a run of steps with the pedal down. Presses separated by at most GAP released steps
(the expert's 0.2 s re-grip of the handle is 2 steps at 10 Hz) form one chain: one correction
carried across re-grips. For each run, round and method this prints the pedal steps in chains
of at least LONG presses ("churn": a correction re-gripped again and again) against all pedal
steps, how many episodes have such a chain, and those episodes' outcomes; and the same for the
rest of the pedal steps.

Usage: regrip_chains.py TASK STORE...
"""
import collections
import sqlite3
import sys

GAP = 3
LONG = 5


def chains(pedal):
    """Lists of (start, end) presses grouped into chains."""
    presses, i = [], 0
    while i < len(pedal):
        if pedal[i]:
            j = i
            while j < len(pedal) and pedal[j]:
                j += 1
            presses.append((i, j))
            i = j
        else:
            i += 1
    out = []
    for p in presses:
        if out and p[0] - out[-1][-1][1] <= GAP:
            out[-1].append(p)
        else:
            out.append([p])
    return out


def main():
    task, stores = sys.argv[1], sys.argv[2:]
    totals = collections.defaultdict(lambda: [0, 0, 0, 0, 0])
    for store in stores:
        con = sqlite3.connect(f"file:{store}/drc.db?mode=ro", uri=True)
        for k in range(3):
            for m in ("drc", "absolute"):
                for ep, score in con.execute(
                        "select episode_id, score from episodes where label = ?", (f"{task}-r{k}-{m}",)):
                    pedal = [r[0] for r in con.execute(
                        "select pedal from steps where episode_id = ? order by step_index", (ep,))]
                    t = totals[(k, m)]
                    churn = sum(sum(b - a for a, b in c) for c in chains(pedal) if len(c) >= LONG)
                    t[0] += sum(pedal)
                    t[1] += churn
                    t[2] += 1
                    if churn:
                        t[3] += 1
                        t[4] += score >= 1.0
    print(f"## {task}: pedal steps in re-grip chains of >= {LONG} presses (gaps <= {GAP} steps), "
          f"{len(stores)} stores pooled\n")
    print("| round | method | episodes | pedal steps | in churning chains | rest | episodes with a churning chain (of them full successes) |")
    print("|---|---|---|---|---|---|---|")
    for (k, m), t in sorted(totals.items()):
        print(f"| {k} | {m} | {t[2]} | {t[0]} | {t[1]} ({t[1] / max(t[0], 1):.0%}) | {t[0] - t[1]} | {t[3]} ({t[4]}) |")
    for k in range(3):
        d, a = totals[(k, "drc")], totals[(k, "absolute")]
        if a[0] and a[0] - a[1]:
            print(f"\nround {k}: DRC / absolute pedal steps {d[0] / a[0]:.2f}; without the churning chains "
                  f"{(d[0] - d[1]) / (a[0] - a[1]):.2f}")


if __name__ == "__main__":
    main()
