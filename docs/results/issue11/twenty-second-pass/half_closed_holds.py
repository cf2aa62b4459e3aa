#!/usr/bin/python3
"""Corrected harvest episodes whose pressed steps held a half-closed gripper: an executed opening
in [0.5, 0.9) with the measured jaws below 0.9 (at 0.55 of the 20 mm stroke the jaws are
narrower than the fruit; the expert's jaws rule sees them as open). Lists every round-0
corrected episode with more than 20 such steps, and round 0's DRC / absolute operator steps
without the scenes whose absolute episode held it for at least 90 % of its pressed steps.

Usage: half_closed_holds.py RUN...   (run folders with their drc.db)
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores  # noqa: E402

QUERY = """
SELECT e.label, e.seed, e.reported_intervention_steps,
       SUM(s.pedal = 1 AND s.ea_open >= 0.5 AND s.ea_open < 0.9 AND s.gp_open < 0.9),
       SUM(s.pedal = 1)
FROM episodes e JOIN steps s ON s.episode_id = e.episode_id
WHERE e.label IN ('harvest-r0-drc', 'harvest-r0-absolute') AND e.ended = 1
GROUP BY e.episode_id"""


def main():
    drc = absolute = 0
    for db, con in open_stores(sys.argv[1:]):
        run = os.path.dirname(db)
        rows = con.execute(QUERY).fetchall()
        stuck = {seed for label, seed, _, held, pressed in rows
                 if label.endswith("absolute") and pressed and held >= 0.9 * pressed}
        for label, seed, steps, held, pressed in rows:
            if held > 20:
                print(f"{os.path.basename(run)} {label} scene {seed}: {held} of {pressed} pressed "
                      f"steps half-closed, {steps} operator steps"
                      f"{' (excluded)' if seed in stuck else ''}")
            if seed in stuck:
                continue
            if label.endswith("-drc"):
                drc += steps
            else:
                absolute += steps
    print(f"round 0 DRC / absolute without the excluded scenes: {drc} / {absolute} = "
          f"{drc / max(1, absolute):.2f}")


if __name__ == "__main__":
    main()
