import sys
# Reads policy_replay's lines (one file per argument) and compares, on wipe's steps 2-10 mm from
# the board face (y = 0.32 m), the executed target's lead toward the board (the label) with the
# policy's predicted lead on the same recorded observation: the share of steps that press
# (lead > 3 mm), the median leads, and the mean absolute difference of the two.
for path in sys.argv[1:]:
    rows = [l.split('\t') for l in open(path)]
    label, pred, err = [], [], []
    for r in rows:
        gy, ey, py = float(r[4]), float(r[7]), float(r[10])
        if 2 <= (0.32 - gy) * 1000 <= 10:
            a, b = (ey - gy) * 1000, (py - gy) * 1000
            label.append(a); pred.append(b); err.append(abs(a - b))
    n = len(label)
    if n == 0:
        print(f"{path}: no steps near the board"); continue
    med = lambda v: sorted(v)[len(v) // 2]
    both = sum(a > 3 and b > 3 for a, b in zip(label, pred))
    lab_p = sum(a > 3 for a in label)
    print(f"{path}: {n} steps near the board; label presses {lab_p / n:.2f}, prediction {sum(b > 3 for b in pred) / n:.2f}"
          f" (of the label's presses {both / max(lab_p, 1):.2f}); median lead label {med(label):+.1f} mm, prediction {med(pred):+.1f} mm;"
          f" mean |difference| {sum(err) / n:.1f} mm")
