#!/usr/bin/python3
"""Where re-grips of the handle go: per corrected phase (harvest-rK-drc, -absolute), the
operator steps, the re-grips (a pedal-up gap of 1-3 steps between two pressed steps: the
expert's clutch_s is 0.2 s, two steps at 10 Hz) and the operator steps pressed after a re-grip
until the next longer release, by the replay's task phase.

Usage: regrip_steps.py REPLAY_BINARY RUN...   (RUN/drc.db)
"""
import collections
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores, replay  # noqa: E402

MAX_REGRIP_GAP = 3
PHASES = ("approach", "grasp", "lift", "retreat", "place")


def count(con, episodes):
    c = collections.Counter()
    for episode_id, episode in episodes.items():
        gap, pressed_before, after_regrip = None, False, False
        for index, pedal in con.execute(
                "SELECT step_index, pedal FROM steps WHERE episode_id = ? ORDER BY step_index",
                (episode_id,)):
            if not pedal:
                gap = (gap or 0) + 1
                continue
            c["steps"] += 1
            if pressed_before and gap and gap <= MAX_REGRIP_GAP:
                c["regrips"] += 1
                after_regrip = True
            elif gap:
                after_regrip = False
            if after_regrip:
                c["after"] += 1
                phase = episode.steps[index].phase if index in episode.steps else "?"
                c["after " + phase] += 1
            gap, pressed_before = 0, True
    return c


def main():
    binary = sys.argv[1]
    print("| run | phase | operator steps | re-grips | pressed after a re-grip | "
          + " | ".join(PHASES) + " |")
    print("|---|---|---|---|---|" + "---|" * len(PHASES))
    totals = collections.defaultdict(collections.Counter)
    for db, con in open_stores(sys.argv[2:]):
        run = os.path.basename(os.path.dirname(db))
        labels = [l for (l,) in con.execute(
            "SELECT DISTINCT label FROM episodes WHERE label LIKE '%-drc' OR label LIKE "
            "'%-absolute' ORDER BY label")]
        for label in labels:
            c = count(con, replay(binary, db, label))
            totals[label.split("-", 1)[1]] += c
            print(f"| {run} | {label} | {c['steps']} | {c['regrips']} | {c['after']} | "
                  + " | ".join(str(c['after ' + p]) for p in PHASES) + " |")
    for label, c in sorted(totals.items()):
        print(f"| all | {label} | {c['steps']} | {c['regrips']} | {c['after']} | "
              + " | ".join(str(c['after ' + p]) for p in PHASES) + " |")


if __name__ == "__main__":
    main()
