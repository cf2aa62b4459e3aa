#!/usr/bin/env python3
"""Issue 11, sixth pass: the fifth pass's drc corrections, round by round.

For each round's `TASK-rR-drc` episodes, pooled over the runs given: drc corrections, how many
were delivered (released by the expert's rule) and how many escalated to absolute, the held drc
steps and the takeover steps (pedal down under absolute, the escalations'), and for comparison
the takeover steps of the same round's `TASK-rR-absolute` episodes. Uses
../fifth-pass/corrections.py's definitions (re-grip gap, escalation window).

Usage: rounds.py RUN_DIR [RUN_DIR ...]   (one task per call)
"""
import collections
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "fifth-pass"))
import corrections as fifth  # noqa: E402


def pedal_steps(con, label, method):
    return con.execute(
        "SELECT COUNT(*) FROM steps JOIN episodes USING (episode_id) "
        "WHERE episodes.label = ? AND steps.pedal = 1 AND steps.method = ?",
        (label, method)).fetchone()[0]


def main(runs):
    totals = collections.defaultdict(collections.Counter)
    task = None
    with tempfile.TemporaryDirectory() as scratch:
        for con, task in fifth.open_runs(runs, scratch):
            for (label,) in con.execute(
                    "SELECT DISTINCT label FROM episodes WHERE label LIKE ? ORDER BY label",
                    (f"{task}-r%-drc",)).fetchall():
                r = int(label[len(task) + 2:].split("-")[0])
                t = totals[r]
                for kind, held, *_ in fifth.corrections(con, label):
                    t[kind] += 1
                    t[f"held {kind}"] += held
                t["drc held"] += pedal_steps(con, label, 1)
                t["drc takeover"] += pedal_steps(con, label, 2)
                t["absolute takeover"] += pedal_steps(con, label.replace("-drc", "-absolute"), 2)
    print(f"{task}, {len(runs)} runs\n")
    print("| round | drc corrections | delivered | escalated | drc held steps | drc escalated "
          "takeover steps | drc total | absolute takeover steps |")
    print("|---|---|---|---|---|---|---|---|")
    for r in sorted(totals):
        t = totals[r]
        print(f"| {r} | {t['delivered'] + t['escalated']} | {t['delivered']} | {t['escalated']} "
              f"| {t['drc held']} | {t['drc takeover']} | {t['drc held'] + t['drc takeover']} "
              f"| {t['absolute takeover']} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
