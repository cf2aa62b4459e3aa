"""The harvest ground truth of stored episodes, from drc-sim-replay --steps (shared by
press_triggers.py, grasp_overshoot.py and failing_precision.py).

replay(binary, db, label) -> {episode_id: Episode}: each episode's scene seed and, by step index,
what the simulator had after that step: whether the jaws closed on it (a grasp attempt), the
fruit's offset in the gripper (mm), the task phase and the sim's `failing` prediction. A replay
that diverges from its stored episode stops the script.

open_stores(runs) yields (RUN/drc.db, a read-only sqlite3 connection to it) for each RUN.
"""
import collections
import re
import sqlite3
import subprocess

Step = collections.namedtuple("Step", "grasp x_mm y_mm z_mm phase failing")
Episode = collections.namedtuple("Episode", "seed steps")

_HEADER = re.compile(r"^(\S+) seed (\d+) ")
_STEP = re.compile(r"^  step\s+(\d+)\s+(GRASP)?\s*jaws\s+\S+ mm  fruit in gripper x\s+(\S+) "
                   r"y\s+(\S+) z\s+(\S+) mm  (\w+)(  failing)?$")


def replay(binary, db, label):
    out = subprocess.run([binary, "--db", db, "--label", label, "--steps"], check=True,
                         capture_output=True, text=True).stdout
    episodes, current = {}, None
    for line in out.splitlines():
        if m := _HEADER.match(line):
            current = episodes.setdefault(m.group(1), Episode(int(m.group(2)), {}))
        elif (m := _STEP.match(line)) and current is not None:
            current.steps[int(m.group(1))] = Step(bool(m.group(2)), float(m.group(3)),
                                                  float(m.group(4)), float(m.group(5)),
                                                  m.group(6), bool(m.group(7)))
        elif "DIVERGED" in line:
            raise SystemExit(f"{db} {label}: a replay diverged")
    return episodes


def open_stores(runs):
    for run in runs:
        db = f"{run}/drc.db"
        yield db, sqlite3.connect(f"file:{db}?mode=ro", uri=True)
