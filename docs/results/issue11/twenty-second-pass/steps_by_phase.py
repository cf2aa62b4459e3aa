#!/usr/bin/python3
"""A round's operator steps (pedal down) of each run by harvest phase (drc-sim-replay's) and the
method the arm recorded (1 drc, 2 absolute): where the corrections' pedal time goes.

Usage: steps_by_phase.py PATH/TO/drc-sim-replay ROUND RUN...
"""
import collections
import os
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores, replay
binary, round_ = sys.argv[1], sys.argv[2]
for db, con in open_stores(sys.argv[3:]):
    for label in (f"harvest-r{round_}-drc", f"harvest-r{round_}-absolute"):
        eps = replay(binary, db, label)
        c = collections.Counter()
        for eid, ep in eps.items():
            for idx, pedal, method in con.execute(
                    "SELECT step_index, pedal, method FROM steps WHERE episode_id=?", (eid,)):
                if pedal and idx in ep.steps:
                    c[(ep.steps[idx].phase, method)] += 1
        print(os.path.basename(os.path.dirname(db)), label, sum(c.values()),
              " ".join(f"{p}/{m}:{n}" for (p, m), n in sorted(c.items())))
