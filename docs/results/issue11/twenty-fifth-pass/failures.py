#!/usr/bin/python3
"""How the episodes of one label failed, pooled over runs: the store's `failure` (the first
failure event the simulator saw) or, without one, its outcome, for every episode below a full
success.

Usage: failures.py LABEL RUN...   (RUN/drc.db; e.g. harvest-r3-eval-raspberry)
"""
import collections
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores  # noqa: E402


def main():
    label, runs = sys.argv[1], sys.argv[2:]
    causes = collections.Counter()
    for _, store in open_stores(runs):
        for failure, outcome in store.execute(
                "SELECT failure, outcome FROM episodes WHERE label = ? AND ended = 1 AND score < 1",
                (label,)):
            causes[failure or outcome] += 1
    print(f"{label}, {len(runs)} runs: " +
          ", ".join(f"{cause} {n}" for cause, n in causes.most_common()))


if __name__ == "__main__":
    main()
