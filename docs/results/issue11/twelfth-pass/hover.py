import sqlite3, sys
# Issue 11, twelfth pass: of the wipe evaluation episodes that never erased any ink (ink_left.py's
# output on stdin; runs under /tmp/runs), those that never reached the board: how close the cloth
# came (320 mm - the largest gripper y) and the share of steps within 20 mm of the board.
# Usage: ink_left.py RUN/drc.db ... | hover.py
runs = {}
for line in sys.stdin:
    f = line.split()
    if f[3] == '-': runs.setdefault((f[0], f[1]), 0); runs[(f[0], f[1])] += 1
for (run, lab), n in sorted(runs.items()):
    db = f"/tmp/runs/{run}/drc.db"
    c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    gaps, near = [], []
    for (e,) in c.execute("select episode_id from episodes where label like ? and ended=1 and score<1", (f'%-{lab}%',)).fetchall():
        ys = [r[0] for r in c.execute("select gp_y from steps where episode_id=?", (e,))]
        if not ys: continue
        gap = (0.32 - max(ys)) * 1000
        if gap <= 0: continue  # touched the board at some point: erased something or pressed off the ink
        gaps.append(gap); near.append(sum(0.32 - y < 0.02 for y in ys) / len(ys))
    print(f"{run} {lab}: {len(gaps)} episodes never in contact; closest approach to the board "
          f"{', '.join(f'{g:.0f}' for g in sorted(gaps))} mm; share of steps within 20 mm "
          f"{', '.join(f'{s:.2f}' for s in near)}")
