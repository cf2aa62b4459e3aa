#!/usr/bin/python3
"""How long the sim's `failing` prediction lasts in the uncorrected twins of the corrected
sessions (drc-sim-replay --steps), split by whether the twin succeeded: for each round, the
scenes, those with any `failing` step, those whose longest unbroken spell reached 1 s (10
control steps), and the longest spells themselves (steps, sorted).

Usage: failing_spells.py REPLAY_BINARY TASK RUN...   (RUN/drc.db; pooled over the runs)
"""
import collections
import re
import sqlite3
import subprocess
import sys

_HEADER = re.compile(r"^(\S+) seed (\d+) ")
CONFIRM_STEPS = 10


def longest_spells(binary, db, label):
    """{scene seed: longest run of consecutive `failing` steps} of the episodes under label."""
    out = subprocess.run([binary, "--db", db, "--label", label, "--steps"], check=True,
                         capture_output=True, text=True).stdout
    longest, seed, spell = {}, None, 0
    for line in out.splitlines():
        if "DIVERGED" in line:
            raise SystemExit(f"{db} {label}: a replay diverged")
        if m := _HEADER.match(line):
            seed, spell = int(m.group(2)), 0
            longest[seed] = 0
        elif line.startswith("  step") and seed is not None:
            spell = spell + 1 if line.endswith("  failing") else 0
            longest[seed] = max(longest[seed], spell)
    return longest


def main():
    binary, task, runs = sys.argv[1], sys.argv[2], sys.argv[3:]
    spells = collections.defaultdict(list)
    for run in runs:
        db = f"{run}/drc.db"
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        labels = [l for (l,) in con.execute(
            "SELECT DISTINCT label FROM episodes WHERE label LIKE ?", (f"{task}-r_-uncorrected",))]
        for label in labels:
            solved = {seed: score >= 1.0 for seed, score in con.execute(
                "SELECT seed, score FROM episodes WHERE label = ? AND ended = 1", (label,))}
            for seed, longest in longest_spells(binary, db, label).items():
                spells[(int(label.split("-")[1][1:]), solved[seed])].append(longest)
    print(f"## {task}: `failing` spells in the uncorrected twins, {len(runs)} runs\n")
    print("| round | twin | scenes | with a spell | with one of 1 s | longest spells, steps |")
    print("|---|---|---|---|---|---|")
    for (k, solved), longest in sorted(spells.items()):
        longest.sort()
        print(f"| {k} | {'solves' if solved else 'fails'} | {len(longest)} | "
              f"{sum(1 for n in longest if n > 0)} | "
              f"{sum(1 for n in longest if n >= CONFIRM_STEPS)} | {' '.join(map(str, longest))} |")


if __name__ == "__main__":
    main()
