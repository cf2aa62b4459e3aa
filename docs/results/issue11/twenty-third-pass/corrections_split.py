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

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores  # noqa: E402

DRC, ABSOLUTE = 1, 2
MAX_GAP = 3


def corrections(con):
    """Yields (scene seed, steps, drc steps, absolute steps, taken drc steps, jaws, command)."""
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
                current = [seed, 0, 0, 0, 0, None, None]
            current[1] += 1
            if method == DRC:
                current[2] += 1
                if pa_open is not None and abs(ea_open - pa_open) > 0.05:
                    current[4] += 1
                    if current[5] is None:
                        current[5], current[6] = gp_open, pa_open
            elif method == ABSOLUTE:
                current[3] += 1
        if current:
            yield current


def kind(c):
    _, _, _, absolute, taken, jaws, command = c
    if not taken:
        take = "gripper not taken"
    elif jaws < 0.5 or command < 0.5:
        take = "taken, jaws or command < 0.5"
    elif jaws < 0.8 or command < 0.8:
        take = "taken, jaws or command in [0.5, 0.8)"
    else:
        take = "taken, jaws and command >= 0.8"
    return take + (", escalated" if absolute else "")


def main():
    args = sys.argv[1:]
    listing = "--list" in args
    args = [a for a in args if a != "--list"]
    totals = {}
    for db, con in open_stores(args):
        run = os.path.basename(os.path.dirname(db))
        for c in corrections(con):
            k = kind(c)
            t = totals.setdefault(k, [0, 0, 0, 0])
            t[0] += 1
            t[1] += c[1]
            t[2] += c[3]
            t[3] += c[4]
            if listing:
                jaws = "" if c[5] is None else f", jaws {c[5]:.2f} command {c[6]:.2f}"
                print(f"{run} scene {c[0]}: {c[1]} steps (drc {c[2]}, absolute {c[3]}, "
                      f"taken {c[4]}{jaws})")
    for k in sorted(totals):
        n, steps, absolute, taken = totals[k]
        print(f"{k}: {n} corrections, {steps} operator steps ({absolute} absolute, {taken} drc "
              f"with the gripper taken)")
    print(f"all: {sum(t[0] for t in totals.values())} corrections, "
          f"{sum(t[1] for t in totals.values())} operator steps")


if __name__ == "__main__":
    main()
