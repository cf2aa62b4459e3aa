#!/usr/bin/python3
"""Operator steps of the corrected phases, rounds 0-2, from runs' stores or results.json: round
0's DRC and absolute steps scene by scene against a baseline (sign test), DRC / absolute by
round and over rounds 0-2, and round 0's DRC against absolute on the same scenes (sign test). A run directory with results.json is read from it; one without
(a run stopped before its report) from its drc.db (episodes.seed is the scene, and
reported_intervention_steps what results.json reports).

Usage: steps_check.py TASK "NEW_RUN..." "BASELINE_RUN..." [ROUNDS]   (same seed order)
ROUNDS (default 0), e.g. 1,2: the rounds whose steps are compared scene by scene with the
baseline's, each and, when more than one, pooled.
"""
import json
import os
import sqlite3
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "twentieth-pass"))
from forecast_check import drc_absolute_rounds, paired_sign  # noqa: E402


def steps_by_scene(run, task, label):
    """{scene: operator steps} of one corrected phase (label like harvest-r0-drc)."""
    results = os.path.join(run, "results.json")
    if os.path.exists(results):
        for row in json.load(open(results))["tasks"][task]["intervention"]:
            if row["label"].startswith(label):
                return {int(k): v for k, v in row["intervention_steps_by_scene"].items()}
        raise KeyError(label)
    con = sqlite3.connect(f"file:{run}/drc.db?mode=ro", uri=True)
    return dict(con.execute("SELECT seed, reported_intervention_steps FROM episodes "
                            "WHERE label = ? AND ended = 1", (label,)).fetchall())


def pooled(runs, task, label):
    return {(i, scene): v for i, run in enumerate(runs)
            for scene, v in steps_by_scene(run, task, label).items()}


def main():
    task, new, base = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
    rounds = [int(r) for r in (sys.argv[4] if len(sys.argv) > 4 else "0").split(",")]
    for method in ("drc", "absolute"):
        a_all, b_all = {}, {}
        for round_ in rounds:
            a = pooled(base, task, f"{task}-r{round_}-{method}")
            b = pooled(new, task, f"{task}-r{round_}-{method}")
            if a.keys() != b.keys():
                raise SystemExit(f"round {round_} {method}: the runs corrected different scenes")
            print(f"round {round_} {method} operator steps, baseline -> new: {sum(a.values())} "
                  f"-> {sum(b.values())} over {len(a)} scenes; {paired_sign(a, b)}")
            a_all.update({(round_,) + k: v for k, v in a.items()})
            b_all.update({(round_,) + k: v for k, v in b.items()})
        if len(rounds) > 1:
            print(f"rounds {','.join(map(str, rounds))} {method} operator steps, baseline -> new: "
                  f"{sum(a_all.values())} -> {sum(b_all.values())} over {len(a_all)} scenes; "
                  f"{paired_sign(a_all, b_all)}")
    for name, runs in (("new", new), ("baseline", base)):
        def steps_of(round_, method, runs=runs):
            return sum(pooled(runs, task, f"{task}-r{round_}-{method}").values())
        print(f"{name}: DRC / absolute operator steps {drc_absolute_rounds(steps_of)}")
    for name, runs in (("new", new), ("baseline", base)):
        drc = pooled(runs, task, f"{task}-r0-drc")
        absolute = pooled(runs, task, f"{task}-r0-absolute")
        if drc.keys() != absolute.keys():
            print(f"{name}: round 0's DRC and absolute corrected different scenes")
            continue
        print(f"{name}: round 0 DRC against absolute on the same scenes: DRC "
              f"{paired_sign(absolute, drc)}")


if __name__ == "__main__":
    main()
