#!/usr/bin/python3
"""Round 0's operator steps (pedal down) of each run by harvest phase (drc-sim-replay's) and the
method the arm recorded (0 drc, 1 absolute): where the corrections' pedal time goes.

Usage: steps_by_phase.py PATH/TO/drc-sim-replay RUN...
"""
import collections
import os
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores, replay
binary = sys.argv[1]
for db, con in open_stores(sys.argv[2:]):
    for label in ("harvest-r0-drc", "harvest-r0-absolute"):
        eps = replay(binary, db, label)
        c = collections.Counter()
        for eid, ep in eps.items():
            for idx, pedal, method in con.execute(
                    "SELECT step_index, pedal, method FROM steps WHERE episode_id=?", (eid,)):
                if pedal and idx in ep.steps:
                    c[(ep.steps[idx].phase, method)] += 1
        print(os.path.basename(os.path.dirname(db)), label, sum(c.values()),
              " ".join(f"{p}/{m}:{n}" for (p, m), n in sorted(c.items())))
