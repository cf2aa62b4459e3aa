#!/usr/bin/python3
"""What an operator who waits as long as it has seen the policy take to put things right by
itself would press for: per run and round (0-2), the longest unbroken `failing` spell of each
evaluation episode the round's policy solved (harvest-rR-eval-raspberry, the policy alone on the
evaluation scenes, which run before the round's corrected sessions), the wait that longest
spell gives (at least 1 s, the present confirm-failing-s), and on the round's uncorrected twins
(the same policy alone on the correction scenes) how many scenes have a spell that long: on the
scenes the twin solves (presses it does not need) and on those it fails (presses it needs),
against the present 1 s.

Usage: calibrated_wait.py REPLAY_BINARY RUN...   (RUN/drc.db)
"""
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "nineteenth-pass"))
sys.path.insert(0, os.path.join(here, "..", "twenty-fourth-pass"))
from sim_replay import open_stores  # noqa: E402
from failing_spells import spells  # noqa: E402

CONFIRM_STEPS = 10  # the present confirm-failing-s, 1 s of 0.1 s control steps


def longest_by_seed(binary, db, con, label):
    """{scene seed: (solved, longest spell in steps)} of the ended episodes under label."""
    solved = {seed: score >= 1.0 for seed, score in con.execute(
        "SELECT seed, score FROM episodes WHERE label = ? AND ended = 1", (label,))}
    return {seed: (solved[seed], max((n for n, _, _ in found), default=0))
            for seed, found in spells(binary, db, label).items() if seed in solved}


def main():
    binary, runs = sys.argv[1], sys.argv[2:]
    totals = {}
    print("| run | round | eval solved | their longest spells, steps | wait, steps | "
          "twins solved: pressable at 1 s / at wait | twins failed: at 1 s / at wait |")
    print("|---|---|---|---|---|---|---|")
    for db, con in open_stores(runs):
        for rnd in (0, 1, 2):
            evals = longest_by_seed(binary, db, con, f"harvest-r{rnd}-eval-raspberry")
            solved_spells = sorted(n for ok, n in evals.values() if ok)
            wait = max([CONFIRM_STEPS] + [n + 1 for n in solved_spells])
            twins = longest_by_seed(binary, db, con, f"harvest-r{rnd}-uncorrected")
            row = []
            for ok in (True, False):
                lengths = [n for s, n in twins.values() if s == ok]
                now = sum(n >= CONFIRM_STEPS for n in lengths)
                then = sum(n >= wait for n in lengths)
                t = totals.setdefault((rnd, ok), [0, 0, 0])
                t[0] += len(lengths)
                t[1] += now
                t[2] += then
                row.append(f"{now} / {then} of {len(lengths)}")
            print(f"| {os.path.basename(os.path.dirname(db))} | {rnd} | {len(solved_spells)} of "
                  f"{len(evals)} | {' '.join(map(str, solved_spells))} | {wait} | "
                  f"{row[0]} | {row[1]} |")
    print()
    for (rnd, ok), (n, now, then) in sorted(totals.items()):
        print(f"round {rnd}, twins {'solved' if ok else 'failed'}: {n} scenes, a spell of 1 s on "
              f"{now}, of the calibrated wait on {then}")


if __name__ == "__main__":
    main()
