#!/usr/bin/python3
"""Why the expert presses on harvest episodes the policy would have finished alone.

For each run store and each round, the corrected episodes (DRC, absolute) are set beside the
same policy's uncorrected episode on the same scene (label harvest-rK-uncorrected). Both start
from the same scene with the same policy, so they are the same episode up to the first press
(checked: the executed targets must agree until then). The uncorrected twin is replayed through
the simulator (drc-sim-replay --steps) for the ground truth the store does not hold: the phase
and the sim's `failing` prediction at each step.

Prints, per round and method, on scenes the policy solved alone (score 1) and on the others:
how many corrected episodes were pressed at all; where the first press began (phase); whether
the twin showed `failing` within the expert's reaction window before it (0.3 s = 3 steps, plus
one step of telemetry age) and, if so, how long that failing spell lasted in the twin, that is
how long the policy took to put it right alone; and the pedal steps of those episodes.

Usage: press_triggers.py REPLAY_BINARY RUN...   (RUN/drc.db)
"""
import collections
import statistics
import sys

from sim_replay import open_stores, replay

WINDOW = 4  # steps before a press in which a failing view could have made the expert press


def main():
    binary, runs = sys.argv[1], sys.argv[2:]
    rows = collections.defaultdict(list)
    for db, con in open_stores(runs):
        for k in range(3):
            twin_truth = {e.seed: e.steps for e in
                          replay(binary, db, f"harvest-r{k}-uncorrected").values()}
            twins = {seed: (eid, score) for eid, seed, score in con.execute(
                "SELECT episode_id, seed, score FROM episodes WHERE label = ?",
                (f"harvest-r{k}-uncorrected",))}
            for method in ("drc", "absolute"):
                for eid, seed in con.execute("SELECT episode_id, seed FROM episodes WHERE label = ?",
                                             (f"harvest-r{k}-{method}",)):
                    pedal = [p for (p,) in con.execute(
                        "SELECT pedal FROM steps WHERE episode_id = ? ORDER BY step_index", (eid,))]
                    twin_id, twin_score = twins[seed]
                    first = next((i for i, p in enumerate(pedal) if p), None)
                    row = {"solved": twin_score >= 1.0, "pedal": sum(pedal), "first": first}
                    if first is not None:
                        a = con.execute("SELECT ea_x, ea_y, ea_z FROM steps WHERE episode_id = ? "
                                        "AND step_index < ? ORDER BY step_index", (eid, first)).fetchall()
                        b = con.execute("SELECT ea_x, ea_y, ea_z FROM steps WHERE episode_id = ? "
                                        "AND step_index < ? ORDER BY step_index", (twin_id, first)).fetchall()
                        row["same_until_press"] = a == b
                        truth = twin_truth[seed]
                        failing = lambda i: i in truth and truth[i].failing
                        if first in truth:
                            row["phase"] = truth[first].phase
                            window = range(max(0, first - WINDOW), first + 1)
                            hit = [i for i in window if failing(i)]
                            if hit:
                                start = hit[0]
                                while failing(start - 1):
                                    start -= 1
                                end = hit[0]
                                while failing(end + 1):
                                    end += 1
                                row["spell_s"] = (end - start + 1) * 0.1
                                row["spell_to_end"] = end + 1 not in truth
                        else:
                            row["phase"] = "after the twin ended"
                    rows[(k, method, row["solved"])].append(row)
    print(f"## harvest: the first press of each corrected episode against its uncorrected twin, "
          f"{len(runs)} runs\n")
    print("| round | method | twin | episodes | pressed | same until the press | first press in "
          "(phase: n) | failing in the twin just before | twin's failing spell, median s "
          "(<= 1 s / runs to the end) | pedal steps |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (k, method, solved), rs in sorted(rows.items(), key=lambda kv: (kv[0][0], kv[0][1], not kv[0][2])):
        pressed = [r for r in rs if r["first"] is not None]
        same = sum(1 for r in pressed if r.get("same_until_press"))
        phases = collections.Counter(r.get("phase", "?") for r in pressed)
        failing = [r for r in pressed if "spell_s" in r]
        spells = [r["spell_s"] for r in failing]
        short = sum(1 for s in spells if s <= 1.0)
        to_end = sum(1 for r in failing if r["spell_to_end"])
        median = f"{statistics.median(spells):.1f}" if spells else "-"
        print(f"| {k} | {method} | {'solved alone' if solved else 'not solved alone'} | {len(rs)} | "
              f"{len(pressed)} | {same} | "
              + ", ".join(f"{p}: {n}" for p, n in phases.most_common())
              + f" | {len(failing)} | {median} ({short} / {to_end}) | {sum(r['pedal'] for r in rs)} |")


if __name__ == "__main__":
    main()
