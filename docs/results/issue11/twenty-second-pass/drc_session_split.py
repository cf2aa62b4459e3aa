#!/usr/bin/python3
"""Where a DRC session's round-0 operator steps go, from the stores: pressed steps the arm ran
as drc (the method recorded with the step), of them those where the operator's gripper command
differed from the policy's (a gripper taken over, |executed - policy opening| > 0.05), and
pressed steps of corrections escalated to absolute.

Usage: drc_session_split.py RUN...   (run folders with their drc.db)
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores  # noqa: E402

QUERY = """
SELECT SUM(s.pedal = 1), SUM(s.pedal = 1 AND s.method = 1),
       SUM(s.pedal = 1 AND s.method = 1 AND ABS(s.ea_open - s.pa_open) > 0.05),
       SUM(s.pedal = 1 AND s.method = 2)
FROM episodes e JOIN steps s ON s.episode_id = e.episode_id
WHERE e.label = ? AND e.ended = 1"""


def main():
    total = [0, 0, 0, 0]
    for db, con in open_stores(sys.argv[1:]):
        run = os.path.dirname(db)
        row = [v or 0 for v in con.execute(QUERY, ("harvest-r0-drc",)).fetchone()]
        total = [t + v for t, v in zip(total, row)]
        print(f"{os.path.basename(run)}: {row[0]} pressed; drc {row[1]} (gripper taken {row[2]}); "
              f"escalated to absolute {row[3]}")
    print(f"all: {total[0]} pressed; drc {total[1]} (gripper taken {total[2]}); escalated to "
          f"absolute {total[3]} ({total[3] / max(1, total[0]):.0%})")


if __name__ == "__main__":
    main()
