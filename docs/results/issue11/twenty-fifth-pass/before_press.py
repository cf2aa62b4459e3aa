#!/usr/bin/python3
"""What the policy's own steps just before a press are, in the data an update learns from:
the successful corrected episodes (drc and absolute, outcome 1: harvest's all-successful D_H)
of rounds 0 and 1 (what the round-1 and round-2 updates add). For each run, the autonomous
steps within N before a press (a held or takeover step after one that was neither) against
the autonomous steps elsewhere: how many of each the sim predicted `failing` on, and the grasp
attempts among them that missed (the jaws closed with the fruit still hanging); pooled, the
task phases of both (added after r49's results, to see which samples the exclusion takes).

Usage: before_press.py REPLAY_BINARY N RUN...   (RUN/drc.db; one line per run, and pooled)
"""
import collections
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores, replay  # noqa: E402

AUTONOMOUS, HELD, TAKEOVER = 1, 2, 4


def count(binary, window, db, store):
    counts = collections.Counter()
    for rnd in (0, 1):
        for method in ("drc", "absolute"):
            label = f"harvest-r{rnd}-{method}"
            scores = dict(store.execute("SELECT episode_id, score FROM episodes WHERE label = ?",
                                        (label,)))
            for episode_id, episode in replay(binary, db, label).items():
                if scores.get(episode_id) != 1.0:
                    continue
                counts["episodes"] += 1
                segment = dict(store.execute(
                    "SELECT step_index, segment FROM steps WHERE episode_id = ?", (episode_id,)))
                before = set()
                for t, s in segment.items():
                    if s in (HELD, TAKEOVER) and segment.get(t - 1) not in (HELD, TAKEOVER):
                        before.update(range(t - window, t))
                for t, step in episode.steps.items():
                    if segment.get(t) != AUTONOMOUS:
                        continue
                    where = "before" if t in before else "elsewhere"
                    counts[where] += 1
                    counts[where + " failing"] += step.failing
                    counts[where + " missed grasps"] += step.grasp and step.phase == "grasp"
                    counts[f"{where} in {step.phase}"] += 1
    return counts


def line(name, c):
    return (f"{name}: {c['episodes']} episodes; autonomous steps within the {N} before a press "
            f"{c['before']} ({c['before failing']} failing, {c['before missed grasps']} missed "
            f"grasps), elsewhere {c['elsewhere']} ({c['elsewhere failing']} failing, "
            f"{c['elsewhere missed grasps']} missed grasps); of all failing autonomous steps "
            f"{c['before failing'] / max(1, c['before failing'] + c['elsewhere failing']):.0%} "
            f"are within the {N} before a press")


if __name__ == "__main__":
    binary, N, runs = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
    pooled = collections.Counter()
    for run, (db, store) in zip(runs, open_stores(runs)):
        c = count(binary, N, db, store)
        pooled.update(c)
        print(line(os.path.basename(run), c))
    print(line("pooled", pooled))
    for where, name in (("before", f"within the {N} before a press"), ("elsewhere", "elsewhere")):
        phases = [f"{k.split(' in ')[1]} {v}" for k, v in sorted(pooled.items())
                  if k.startswith(where + " in ")]
        print(f"pooled, autonomous steps {name} by phase: {', '.join(phases)}")
