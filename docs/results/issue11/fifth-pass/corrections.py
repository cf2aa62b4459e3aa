#!/usr/bin/env python3
"""Issue 11, fifth pass: which drc corrections escalate, and how the policy's target moves.

Reads the stores of drc-experiment runs (RUN/drc.db, copied first so the original stays
untouched) and prints, per task:
  1. the drc corrections of the `TASK-rR-drc` episodes (presses of one correction merged across
     the expert's re-grips: gaps of at most 3 steps), how many were released by the expert's rule
     ("delivered") and how many escalated (an absolute press within 6 steps after), how many of
     those sat at the 50 mm offset cap for at least 9 held steps, and the held steps of each kind;
  2. for each kind, the median over corrections of: held steps, the spread (max - min) of the
     policy's own x and z target while held, and the largest move of that target (x, z) at a chunk
     boundary (every 8 steps) inside the correction;
  3. for the evaluation episodes of rounds 0 and 3 (autonomous steps only), the median and 90th
     percentile of the policy target's move between consecutive steps, inside a chunk and across
     a chunk boundary.

Usage: corrections.py RUN_DIR [RUN_DIR ...]   (e.g. docs/results/issue11's h3-s1..3, w5-s1..3
runs; their stores are not committed: rerun the commands in ../README.md to make them)
"""
import collections
import math
import os
import shutil
import sqlite3
import sys
import tempfile

CHUNK = 8  # executed steps per chunk
CAP_M = 0.049  # "at the cap": the offset's norm within 1 mm of drc-arm's 50 mm default
REGRIP_GAP = 3
ESCALATION_WINDOW = 6


def open_copy(run, scratch):
    db = os.path.join(scratch, os.path.basename(os.path.normpath(run)) + ".db")
    shutil.copy(os.path.join(run, "drc.db"), db)
    if os.path.exists(os.path.join(run, "drc.db-wal")):
        shutil.copy(os.path.join(run, "drc.db-wal"), db + "-wal")
    return sqlite3.connect(db)


def open_runs(runs, scratch):
    """(connection to a copy of the run's store, its task) for each run with drc-corrected
    episodes; runs without any are skipped."""
    for run in runs:
        con = open_copy(run, scratch)
        row = con.execute("SELECT task FROM episodes WHERE label LIKE '%-drc' LIMIT 1").fetchone()
        if row is not None:
            yield con, row[0]


def median(values):
    values = sorted(values)
    return values[len(values) // 2] if values else float("nan")


def quantile(values, q):
    values = sorted(values)
    return values[int(q * (len(values) - 1))] if values else float("nan")


def corrections(con, label_like="%-drc"):
    """(kind, held steps, capped steps, x spread mm, z spread mm, largest boundary move mm)."""
    out = []
    for (episode,) in con.execute("SELECT episode_id FROM episodes WHERE label LIKE ?",
                                  (label_like,)):
        rows = con.execute(
            "SELECT step_index, pedal, method, pa_x, pa_z, off_dx, off_dy, off_dz FROM steps "
            "WHERE episode_id = ? ORDER BY step_index", (episode,)).fetchall()
        i = 0
        while i < len(rows):
            if not (rows[i][1] and rows[i][2] == 1):  # a held drc step starts a correction
                i += 1
                continue
            j = last = i
            while j < len(rows) and rows[j][2] == 1 and (rows[j][1] or j - last <= REGRIP_GAP):
                if rows[j][1]:
                    last = j
                j += 1
            span = rows[i:last + 1]
            held = [r for r in span if r[1]]
            escalated = any(r[1] and r[2] == 2 for r in rows[last + 1:last + 1 + ESCALATION_WINDOW])
            capped = sum(math.sqrt(r[5] ** 2 + r[6] ** 2 + r[7] ** 2) >= CAP_M for r in held)
            moves = [1000 * math.hypot(b[3] - a[3], b[4] - a[4])
                     for a, b in zip(span, span[1:]) if b[0] % CHUNK == 0]
            out.append(("escalated" if escalated else "delivered", len(held), capped,
                        1000 * (max(r[3] for r in span) - min(r[3] for r in span)),
                        1000 * (max(r[4] for r in span) - min(r[4] for r in span)),
                        max(moves) if moves else 0.0))
            i = last + 1
    return out


def target_moves(con, label):
    inside, boundary = [], []
    for (episode,) in con.execute("SELECT episode_id FROM episodes WHERE label = ?", (label,)):
        rows = con.execute(
            "SELECT step_index, pa_x, pa_y, pa_z, pedal, segment FROM steps WHERE episode_id = ? "
            "ORDER BY step_index", (episode,)).fetchall()
        for a, b in zip(rows, rows[1:]):
            if a[4] or b[4] or a[5] != 1 or b[5] != 1:  # autonomous steps only
                continue
            move = 1000 * math.dist(a[1:4], b[1:4])
            (boundary if b[0] % CHUNK == 0 else inside).append(move)
    return inside, boundary


def main(runs):
    by_task = collections.defaultdict(list)
    with tempfile.TemporaryDirectory() as scratch:
        for run in runs:
            con = open_copy(run, scratch)
            task = con.execute("SELECT task FROM episodes WHERE label LIKE '%-drc' LIMIT 1").fetchone()
            if task is None:
                print(f"{run}: no drc-corrected episodes", file=sys.stderr)
                continue
            task = task[0]
            by_task[task] += corrections(con)
            for r in (0, 3):
                label = next((l for (l,) in con.execute(
                    "SELECT DISTINCT label FROM episodes WHERE label LIKE ?", (f"{task}-r{r}-eval-%",))), None)
                if label is None:
                    continue
                inside, boundary = target_moves(con, label)
                print(f"{os.path.basename(os.path.normpath(run))} {label}: policy target move per step, "
                      f"inside a chunk median {median(inside):.1f} mm (p90 {quantile(inside, .9):.1f}), "
                      f"across a boundary median {median(boundary):.1f} mm (p90 {quantile(boundary, .9):.1f})")
    for task, rows in by_task.items():
        kinds = collections.Counter(r[0] for r in rows)
        at_cap = sum(1 for r in rows if r[0] == "escalated" and r[2] >= 9)
        print(f"\n{task}: {len(rows)} drc corrections, {kinds['delivered']} delivered, "
              f"{kinds['escalated']} escalated ({at_cap} of them at the cap for >= 9 held steps); "
              f"held steps delivered / escalated "
              f"{sum(r[1] for r in rows if r[0] == 'delivered')} / {sum(r[1] for r in rows if r[0] == 'escalated')}")
        for kind in ("delivered", "escalated"):
            sel = [r for r in rows if r[0] == kind]
            print(f"  {kind:9s}: median held steps {median([r[1] for r in sel])}, spread of the policy's "
                  f"x target {median([r[3] for r in sel]):.1f} mm, z {median([r[4] for r in sel]):.1f} mm, "
                  f"largest move at a chunk boundary {median([r[5] for r in sel]):.1f} mm")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
