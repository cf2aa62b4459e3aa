#!/usr/bin/python3
"""Round 0's DRC-session corrections, one by one, from the stores. A correction is a run of
pressed steps with let-go gaps of at most 3 steps (a pedal re-grip, an escalation's clutch).
For each: its operator steps, how many the arm ran as drc and as absolute (escalated), how many
of the drc ones held a gripper the expert had taken (|executed - policy opening| > 0.05), and
the measured jaw opening and the policy's command at the first such step (what made the expert
take it: jaws measured below 0.5 or commanded below 0.5 fire either rule; in [0.5, 0.8) only
jaws-shut-below=0.8). Prints per run the corrections by kind and, with --list, every one.

Usage: corrections_split.py [--list] RUN...   (run folders with their drc.db)
"""
import os
import sys
from dataclasses import dataclass
from typing import Optional

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores  # noqa: E402

DRC, ABSOLUTE = 1, 2
MAX_GAP = 3


@dataclass
class Correction:
    seed: int
    steps: int = 0
    drc: int = 0
    absolute: int = 0
    taken: int = 0  # drc steps with the gripper taken
    # Measured jaws and the policy's command at the first taken step (None: never taken).
    jaws: Optional[float] = None
    command: Optional[float] = None


def corrections(con):
    """Yields every round-0 DRC-session Correction, episode by episode."""
    for episode, seed in con.execute("SELECT episode_id, seed FROM episodes WHERE label = "
                                     "'harvest-r0-drc' AND ended = 1 ORDER BY seed"):
        rows = con.execute("SELECT pedal, method, gp_open, pa_open, ea_open FROM steps "
                           "WHERE episode_id = ? ORDER BY step_index", (episode,)).fetchall()
        current, gap = None, 0
        for pedal, method, gp_open, pa_open, ea_open in rows:
            if not pedal:
                gap += 1
                if current and gap > MAX_GAP:
                    yield current
                    current = None
                continue
            gap = 0
            if current is None:
                current = Correction(seed)
            current.steps += 1
            if method == DRC:
                current.drc += 1
                if pa_open is not None and abs(ea_open - pa_open) > 0.05:
                    current.taken += 1
                    if current.jaws is None:
                        current.jaws, current.command = gp_open, pa_open
            elif method == ABSOLUTE:
                current.absolute += 1
        if current:
            yield current


def kind(c):
    if not c.taken:
        take = "gripper not taken"
    elif c.jaws < 0.5 or c.command < 0.5:
        take = "taken, jaws or command < 0.5"
    elif c.jaws < 0.8 or c.command < 0.8:
        take = "taken, jaws or command in [0.5, 0.8)"
    else:
        take = "taken, jaws and command >= 0.8"
    return take + (", escalated" if c.absolute else "")


def main():
    args = sys.argv[1:]
    listing = "--list" in args
    args = [a for a in args if a != "--list"]
    by_kind = {}
    for db, con in open_stores(args):
        run = os.path.basename(os.path.dirname(db))
        for c in corrections(con):
            by_kind.setdefault(kind(c), []).append(c)
            if listing:
                jaws = "" if c.jaws is None else f", jaws {c.jaws:.2f} command {c.command:.2f}"
                print(f"{run} scene {c.seed}: {c.steps} steps (drc {c.drc}, absolute "
                      f"{c.absolute}, taken {c.taken}{jaws})")
    for k in sorted(by_kind):
        cs = by_kind[k]
        print(f"{k}: {len(cs)} corrections, {sum(c.steps for c in cs)} operator steps "
              f"({sum(c.absolute for c in cs)} absolute, {sum(c.taken for c in cs)} drc with the "
              f"gripper taken)")
    everything = [c for cs in by_kind.values() for c in cs]
    print(f"all: {len(everything)} corrections, {sum(c.steps for c in everything)} operator steps")


if __name__ == "__main__":
    main()
