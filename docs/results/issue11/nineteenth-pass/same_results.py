#!/usr/bin/python3
"""Whether two runs of the same command gave the same episodes: every evaluation's and every
corrected phase's score per scene and operator steps per scene, round by round.

Usage: same_results.py TASK RUN_A RUN_B   (prints each difference, then a verdict)
"""
import json
import sys


def phases(run, task):
    t = json.load(open(f"{run}/results.json"))["tasks"][task]
    out = {}
    for row in t["success"]:
        out[row["label"]] = {"scores": row["scores_by_scene"]}
    for row in t["intervention"]:
        out[row["label"]] = {"scores": row["scores_by_scene"],
                             "steps": row["intervention_steps_by_scene"]}
        out[row["uncorrected"]["label"]] = {"scores": row["uncorrected"]["scores_by_scene"]}
    return out


def main():
    task, a, b = sys.argv[1:4]
    pa, pb = phases(a, task), phases(b, task)
    differences = 0
    for label in sorted(set(pa) | set(pb)):
        if pa.get(label) != pb.get(label):
            differences += 1
            print(f"{label}: {pa.get(label)} against {pb.get(label)}")
    print(f"{a} against {b}: {len(pa)} phases, "
          + ("the same episodes" if differences == 0 else f"{differences} phases differ"))


if __name__ == "__main__":
    main()
