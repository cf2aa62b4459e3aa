#!/usr/bin/python3
"""How long the sim's `failing` prediction lasts in the uncorrected twins of the corrected
sessions (drc-sim-replay --steps), split by whether the twin succeeded: for each round, the
scenes, those with any `failing` step, those whose longest unbroken spell reached 1 s (10
control steps), and the longest spells themselves (steps, sorted). Then every spell of 1 s or
more on the scenes the twin solves, by the phase it started in and whether the jaws closed
during it or on the step after (a grasp attempt: harvest only; the prediction came true and the
policy recovered).

Usage: failing_spells.py REPLAY_BINARY TASK RUN...   (RUN/drc.db; pooled over the runs)
"""
import collections
import re
import subprocess
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores  # noqa: E402

_HEADER = re.compile(r"^(\S+) seed (\d+) ")
CONFIRM_STEPS = 10


def spells(binary, db, label):
    """{scene seed: [(length, phase at its start, grasp attempt)]}: every unbroken run of
    `failing` steps of the episodes under label."""
    out = subprocess.run([binary, "--db", db, "--label", label, "--steps"], check=True,
                         capture_output=True, text=True).stdout
    episodes, steps = {}, None
    for line in out.splitlines():
        if "DIVERGED" in line:
            raise SystemExit(f"{db} {label}: a replay diverged")
        if m := _HEADER.match(line):
            steps = episodes.setdefault(int(m.group(2)), [])
        elif line.startswith("  step") and steps is not None:
            words = line.split()
            if words[2] == "fruit":
                continue  # an event line (a fruit let go or torn off), not a step of its own
            failing = words[-1] == "failing"
            steps.append((failing, words[-2] if failing else words[-1], " GRASP " in line))
    found = {}
    for seed, steps in episodes.items():
        found[seed] = []
        i = 0
        while i < len(steps):
            if not steps[i][0]:
                i += 1
                continue
            j = i
            while j + 1 < len(steps) and steps[j + 1][0]:
                j += 1
            found[seed].append((j - i + 1, steps[i][1], any(s[2] for s in steps[i:j + 2])))
            i = j + 1
    return found


def main():
    binary, task, runs = sys.argv[1], sys.argv[2], sys.argv[3:]
    longest = collections.defaultdict(list)
    solved_spells = collections.Counter()
    for db, con in open_stores(runs):
        labels = [l for (l,) in con.execute(
            "SELECT DISTINCT label FROM episodes WHERE label LIKE ?", (f"{task}-r_-uncorrected",))]
        for label in labels:
            k = int(label.split("-")[1][1:])
            solved = {seed: score >= 1.0 for seed, score in con.execute(
                "SELECT seed, score FROM episodes WHERE label = ? AND ended = 1", (label,))}
            for seed, found in spells(binary, db, label).items():
                longest[(k, solved[seed])].append(max((n for n, _, _ in found), default=0))
                if solved[seed]:
                    for n, phase, grasp in found:
                        if n >= CONFIRM_STEPS:
                            solved_spells[(k, phase, grasp)] += 1
    print(f"## {task}: `failing` spells in the uncorrected twins, {len(runs)} runs\n")
    print("| round | twin | scenes | with a spell | with one of 1 s | longest spells, steps |")
    print("|---|---|---|---|---|---|")
    for (k, solved), lengths in sorted(longest.items()):
        lengths.sort()
        print(f"| {k} | {'solves' if solved else 'fails'} | {len(lengths)} | "
              f"{sum(1 for n in lengths if n > 0)} | "
              f"{sum(1 for n in lengths if n >= CONFIRM_STEPS)} | {' '.join(map(str, lengths))} |")
    print(f"\nSpells of 1 s or more on the scenes the twin solves, by phase at their start:\n")
    print("| round | phase | with a grasp attempt | without |")
    print("|---|---|---|---|")
    for k, phase in sorted({(k, phase) for k, phase, _ in solved_spells}):
        print(f"| {k} | {phase} | {solved_spells[(k, phase, True)]} | "
              f"{solved_spells[(k, phase, False)]} |")


if __name__ == "__main__":
    main()
