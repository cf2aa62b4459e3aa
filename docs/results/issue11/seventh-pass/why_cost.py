#!/usr/bin/env python3
"""Issue 11, seventh pass: why drc's operator cost rises after each update (the sixth pass's
blended runs), round by round. Measurement only; written before the b7 runs were read.

For each round R of the runs given (one task), pooled, from the stores:
  - drc-corrected episodes (`TASK-rR-drc`): how many episodes had any press, drc corrections
    (the fifth pass's definition: presses merged across re-grips), delivered / escalated, held
    drc steps, escalated takeover steps, and the medians per correction of held steps and of the
    largest move of the policy's own target at a chunk boundary;
  - absolute-corrected episodes (`TASK-rR-absolute`): episodes with any press, presses, takeover
    steps, median steps per press;
  - the spread (max - min) of the policy's own x and z target while a correction is held, per
    kind (added after reading seeds 1-2's first table, which showed more escalations after each
    update without larger boundary moves);
  - evaluation episodes (`TASK-rR-eval-*`): the policy target's move per autonomous step, inside
    a chunk and across a boundary (median, p90), and the success count.

Usage: why_cost.py RUN_DIR [RUN_DIR ...]
"""
import collections
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "fifth-pass"))
import corrections as fifth  # noqa: E402


def presses(con, label, method):
    """(episodes, episodes with a press, presses, pedal steps) of one label and method."""
    episodes = with_press = count = steps = 0
    for (episode,) in con.execute("SELECT episode_id FROM episodes WHERE label = ?", (label,)):
        episodes += 1
        rows = con.execute("SELECT pedal, method FROM steps WHERE episode_id = ? ORDER BY step_index",
                           (episode,)).fetchall()
        down = [bool(p) and m == method for p, m in rows]
        n = sum(1 for a, b in zip([False] + down, down) if b and not a)
        count += n
        steps += sum(down)
        with_press += n > 0
    return episodes, with_press, count, steps


def main(runs):
    t = collections.defaultdict(collections.Counter)
    lists = collections.defaultdict(lambda: collections.defaultdict(list))
    task = None
    with tempfile.TemporaryDirectory() as scratch:
        for con, task in fifth.open_runs(runs, scratch):
            for r in range(0, 4):
                drc, absolute = f"{task}-r{r}-drc", f"{task}-r{r}-absolute"
                for kind, held, _capped, x_spread, z_spread, move in fifth.corrections(con, drc):
                    t[r][kind] += 1
                    lists[r][f"held {kind}"].append(held)
                    lists[r][f"move {kind}"].append(move)
                    lists[r][f"x {kind}"].append(x_spread)
                    lists[r][f"z {kind}"].append(z_spread)
                e, w, n, s = presses(con, drc, 1)
                t[r]["drc episodes"] += e
                t[r]["drc pressed episodes"] += w
                t[r]["drc held"] += s
                t[r]["drc takeover"] += presses(con, drc, 2)[3]
                e, w, n, s = presses(con, absolute, 2)
                t[r]["abs episodes"] += e
                t[r]["abs pressed episodes"] += w
                t[r]["abs presses"] += n
                t[r]["abs steps"] += s
                for (label,) in con.execute("SELECT DISTINCT label FROM episodes WHERE label LIKE ?",
                                            (f"{task}-r{r}-eval-%",)).fetchall():
                    inside, boundary = fifth.target_moves(con, label)
                    lists[r]["eval inside"] += inside
                    lists[r]["eval boundary"] += boundary
                    ok, n = con.execute("SELECT COALESCE(SUM(score >= 1), 0), COUNT(*) FROM episodes "
                                        "WHERE label = ?", (label,)).fetchone()
                    t[r]["eval successes"] += ok
                    t[r]["eval trials"] += n
    m, q = fifth.median, fifth.quantile
    print(f"{task}, {len(runs)} runs\n")
    print("| round | eval success | drc: pressed episodes | corrections (delivered / escalated) "
          "| held steps per correction, median (delivered / escalated) | largest boundary move "
          "in a correction, median mm (delivered / escalated) | drc held + takeover steps "
          "| absolute: pressed episodes | presses | takeover steps | steps per press |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(t):
        c, l = t[r], lists[r]
        if c["drc episodes"] == 0 and c["eval trials"] == 0:
            continue
        per_press = c["abs steps"] / c["abs presses"] if c["abs presses"] else float("nan")
        print(f"| {r} | {c['eval successes']}/{c['eval trials']} "
              f"| {c['drc pressed episodes']}/{c['drc episodes']} "
              f"| {c['delivered'] + c['escalated']} ({c['delivered']} / {c['escalated']}) "
              f"| {m(l['held delivered'])} / {m(l['held escalated'])} "
              f"| {m(l['move delivered']):.1f} / {m(l['move escalated']):.1f} "
              f"| {c['drc held']} + {c['drc takeover']} = {c['drc held'] + c['drc takeover']} "
              f"| {c['abs pressed episodes']}/{c['abs episodes']} | {c['abs presses']} "
              f"| {c['abs steps']} | {per_press:.1f} |")
    print("\n| round | spread of the policy's own target while held, median x / z mm: delivered "
          "| escalated |")
    print("|---|---|---|")
    for r in sorted(t):
        l = lists[r]
        if not (l["x delivered"] or l["x escalated"]):
            continue
        print(f"| {r} | {m(l['x delivered']):.1f} / {m(l['z delivered']):.1f} "
              f"| {m(l['x escalated']):.1f} / {m(l['z escalated']):.1f} |")
    print("\n| round | eval: policy target move inside a chunk, median (p90) mm | across a boundary |")
    print("|---|---|---|")
    for r in sorted(t):
        l = lists[r]
        if not l["eval inside"]:
            continue
        print(f"| {r} | {m(l['eval inside']):.1f} ({q(l['eval inside'], .9):.1f}) "
              f"| {m(l['eval boundary']):.1f} ({q(l['eval boundary'], .9):.1f}) |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
