#!/usr/bin/python3
"""Round 0's DRC-session corrections that went on as absolute, from the stores: for each
escalation (a run of pressed drc steps followed, after at most a 3-step let-go, by pressed
absolute steps), whether the drc part had its offset at the arm's 5 cm cap for at least 10
steps (the expert's escalate_after_s: 1 s) or not (then drc_patience_s, 3 s, ran out), the
operator steps of the drc part and of the absolute part (up to its first let-go: with the
clutch that is the whole absolute correction, with the default expert's pedal re-grips only its
first grip), and how many of the drc part's steps
held a gripper the expert had taken over (|executed - policy opening| > 0.05).

Usage: escalations.py RUN...   (run folders with their drc.db)
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "nineteenth-pass"))
from sim_replay import open_stores  # noqa: E402

OFFSET_CAPPED = 1 << 1  # storage::kSafetyOffsetTranslationClamped


def escalations(con):
    """Yields (drc steps, capped drc steps, gripper-taken drc steps, absolute steps) per
    escalated correction."""
    for (episode,) in con.execute("SELECT episode_id FROM episodes WHERE label = "
                                  "'harvest-r0-drc' AND ended = 1"):
        rows = con.execute("SELECT pedal, method, safety_flags, ABS(ea_open - pa_open) > 0.05 "
                           "FROM steps WHERE episode_id = ? ORDER BY step_index",
                           (episode,)).fetchall()
        drc = capped = taken = gap = 0
        i = 0
        while i < len(rows):
            pedal, method, flags, gripper_taken = rows[i]
            if pedal and method == 1:
                drc, gap = drc + 1, 0
                capped += bool(flags & OFFSET_CAPPED)
                taken += bool(gripper_taken)
            elif pedal and method == 2 and drc:
                absolute = 0
                while i < len(rows) and rows[i][0] and rows[i][1] == 2:
                    absolute += 1
                    i += 1
                yield drc, capped, taken, absolute
                drc = capped = taken = 0
                continue
            elif not pedal:
                gap += 1
                if gap > 3:
                    drc = capped = taken = 0
            i += 1


def main():
    totals = {"cap": [0, 0, 0, 0, 0], "patience": [0, 0, 0, 0, 0]}
    for _, con in open_stores(sys.argv[1:]):
        for drc, capped, taken, absolute in escalations(con):
            t = totals["cap" if capped >= 10 else "patience"]
            for k, v in enumerate((1, drc, taken, absolute, taken > drc // 2)):
                t[k] += v
    for why, (n, drc, taken, absolute, mostly_taken) in totals.items():
        print(f"escalated at the {why}: {n} corrections ({mostly_taken} of them with the gripper "
              f"taken over for most of the drc part), {drc} drc steps before ({taken} with the "
              f"gripper taken), {absolute} absolute steps after")


if __name__ == "__main__":
    main()
