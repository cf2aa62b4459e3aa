import sys
# Issue 11, fourteenth pass: does the learned wipe policy reproduce the press where it was taught
# one? Reads policy_replay's lines (episode step segment gripper xyz executed xyz predicted xyz,
# metres; one file per argument). For the steps 2-10 mm in front of the board (y = 0.32 m, as
# twelfth-pass/press_lead.py), by segment (1 autonomous, 2 held, 3 decaying, 4 takeover, which
# includes teleop demonstrations): the share whose executed target leads the gripper toward the
# board by more than the 3 mm a press needs, the share whose predicted target does, of the
# executed presses the share the prediction also presses, and the quartiles of predicted -
# executed lead (mm). Then the takeover steps of all the files pooled.
# Usage: press_fit.py FILE.tsv [...]
NAMES = {1: 'autonomous', 2: 'held', 3: 'decaying', 4: 'takeover'}


def near_board(path):
    for line in open(path):
        r = line.split('\t')
        gy, ey, py = float(r[4]), float(r[7]), float(r[10])
        if 2 <= (0.32 - gy) * 1000 <= 10:
            yield int(r[2]), (ey - gy) * 1000, (py - gy) * 1000


def describe(leads):
    pressed = [p for e, p in leads if e > 3]
    diff = sorted(p - e for e, p in leads)
    q = lambda f: diff[int(f * (len(diff) - 1))]
    return (f"{len(leads)} steps: executed presses {len(pressed)} ({len(pressed) / len(leads):.2f}), "
            f"predicted {sum(p > 3 for _, p in leads) / len(leads):.2f}, of the executed presses "
            f"predicted {sum(p > 3 for p in pressed)} ({sum(p > 3 for p in pressed) / max(1, len(pressed)):.2f}), "
            f"predicted - executed lead p25 {q(.25):+.1f} p50 {q(.5):+.1f} p75 {q(.75):+.1f} mm")


pooled = []
for path in sys.argv[1:]:
    by = {}
    for seg, e, p in near_board(path):
        by.setdefault(seg, []).append((e, p))
    pooled += by.get(4, [])
    print(f"{path.split('/')[-1]}: " + "; ".join(f"{NAMES.get(s, s)} {describe(v)}" for s, v in sorted(by.items())))
if pooled:
    print(f"takeover steps of the {len(sys.argv) - 1} files pooled: {describe(pooled)}")
