#!/usr/bin/python3
"""How cleanly the policy of each round grasps on its own: in the uncorrected twins of the
corrected sessions (harvest-rR-uncorrected, the round's policy alone on the corrected scenes),
the scenes it solves, how many of them took more than one grasp attempt (a miss it recovered
from), and the attempts and `failing` steps on them; then the same for the scenes it fails.

Usage: twin_grasps.py REPLAY_BINARY RUN...   (RUN/drc.db; rounds 0-2, pooled over the runs)
"""
import collections
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores, replay  # noqa: E402


def main():
    binary, runs = sys.argv[1], sys.argv[2:]
    by_round = collections.defaultdict(collections.Counter)
    for db, store in open_stores(runs):
        for rnd in (0, 1, 2):
            label = f"harvest-r{rnd}-uncorrected"
            scores = dict(store.execute("SELECT episode_id, score FROM episodes WHERE label = ?",
                                        (label,)))
            for episode_id, episode in replay(binary, db, label).items():
                kind = "solved" if scores.get(episode_id) == 1.0 else "failed"
                attempts = sum(step.grasp for step in episode.steps.values())
                c = by_round[rnd]
                c[kind] += 1
                c[kind + " retried"] += attempts > 1
                c[kind + " attempts"] += attempts
                c[kind + " failing"] += sum(step.failing for step in episode.steps.values())
    for rnd, c in sorted(by_round.items()):
        print(f"round {rnd}: solved {c['solved']}/{c['solved'] + c['failed']}, "
              f"{c['solved retried']} of them with more than one grasp attempt "
              f"({c['solved attempts']} attempts, {c['solved failing']} failing steps); "
              f"failed {c['failed']} ({c['failed attempts']} attempts, "
              f"{c['failed failing']} failing steps)")


if __name__ == "__main__":
    main()
