#!/usr/bin/python3
"""Whether a harvest press in the grasp phase overshoots: the fruit's lateral and vertical
offset in the gripper (x, z; from drc-sim-replay --steps) at the press's first step, e0, against
the same offset over the press and the 2 s after it. The press overshoots when the offset comes
to point the other way by more than half of |e0| (projection on e0 below -|e0| / 2), and it
oscillates when it does so and then comes back past +|e0| / 2. Presses with |e0| < 5 mm (little
to correct) are counted apart. Presses of one episode are not independent, so each episode is
counted too (episodes with a grasp press of >= 5 mm, and those with one that overshoots), and
the two methods are compared by Fisher's exact test on episodes, per round and pooled.

Usage: grasp_overshoot.py REPLAY_BINARY RUN...   (RUN/drc.db)
"""
import collections
from math import comb
import math
import sys

from sim_replay import open_stores, replay

def fisher(a, n1, b, n2):
    """Two-sided Fisher exact p of a/n1 against b/n2."""
    k, n = a + b, n1 + n2
    if n1 == 0 or n2 == 0:
        return 1.0
    p = lambda x: comb(n1, x) * comb(n2, k - x) / comb(n, k)
    observed = p(a)
    return min(1.0, sum(p(x) for x in range(max(0, k - n2), min(k, n1) + 1)
                        if p(x) <= observed * (1 + 1e-9)))


def main():
    binary, runs = sys.argv[1], sys.argv[2:]
    counts = collections.defaultdict(collections.Counter)
    for db, con in open_stores(runs):
        for k in range(3):
            for method in ("drc", "absolute"):
                label = f"harvest-r{k}-{method}"
                truth = {eid: {i: (st.x_mm, st.z_mm, st.phase) for i, st in e.steps.items()}
                         for eid, e in replay(binary, db, label).items()}
                c = counts[(k, method)]
                for episode, steps in truth.items():
                    pedal = dict(con.execute(
                        "SELECT step_index, pedal FROM steps WHERE episode_id = ?", (episode,)))
                    episode_over, episode_pressed = False, False
                    for i in sorted(pedal):
                        if not pedal[i] or pedal.get(i - 1, 0) or i not in steps:
                            continue
                        ex, ez, phase = steps[i]
                        if phase != "grasp":
                            continue
                        end = i
                        while pedal.get(end + 1, 0):
                            end += 1
                        size = math.hypot(ex, ez)
                        c["presses"] += 1
                        if size < 5.0:
                            c["small"] += 1
                            continue
                        ux, uz = ex / size, ez / size
                        over, back = False, False
                        for j in range(i, end + 21):
                            if j not in steps or steps[j][2] != "grasp":
                                break
                            along = steps[j][0] * ux + steps[j][1] * uz
                            if along < -size / 2:
                                over = True
                            elif over and along > size / 2:
                                back = True
                        c["corrected"] += 1
                        c["overshoot"] += over
                        c["oscillate"] += back
                        episode_pressed = True
                        episode_over = episode_over or over
                    c["episodes pressed"] += episode_pressed
                    c["episodes over"] += episode_over
    print(f"## harvest: presses begun in the grasp phase, {len(runs)} runs\n")
    print("| round | method | presses | offset at the press < 5 mm | the rest | overshoot past half "
          "the offset | and back again | episodes with such a press: overshooting |")
    print("|---|---|---|---|---|---|---|---|")
    for (k, method), c in sorted(counts.items()):
        n = c["corrected"]
        pct = lambda x: f"{x} ({100 * x / n:.0f} %)" if n else str(x)
        print(f"| {k} | {method} | {c['presses']} | {c['small']} | {n} | {pct(c['overshoot'])} | "
              f"{pct(c['oscillate'])} | {c['episodes over']} of {c['episodes pressed']} |")
    print("\nEpisodes with an overshooting grasp press, drc against absolute (Fisher exact, two-sided):")
    pooled = collections.Counter()
    for k in sorted({k for k, _ in counts}):
        d, a = counts[(k, "drc")], counts[(k, "absolute")]
        for key, c in (("d", d), ("a", a)):
            pooled[key + "over"] += c["episodes over"]
            pooled[key + "n"] += c["episodes pressed"]
        print(f"- round {k}: {d['episodes over']}/{d['episodes pressed']} against "
              f"{a['episodes over']}/{a['episodes pressed']}, p = "
              f"{fisher(d['episodes over'], d['episodes pressed'], a['episodes over'], a['episodes pressed']):.2g}")
    print(f"- pooled: {pooled['dover']}/{pooled['dn']} against {pooled['aover']}/{pooled['an']}, p = "
          f"{fisher(pooled['dover'], pooled['dn'], pooled['aover'], pooled['an']):.2g}")


if __name__ == "__main__":
    main()
