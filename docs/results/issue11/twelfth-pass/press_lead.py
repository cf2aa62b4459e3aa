import sqlite3, sys
# Near the board but not touching (2-10 mm from its face): the executed target's lead toward the
# board (target y - gripper y, mm) in each kind of episode; presses need > +3 mm.
LABELS = ('demo', 'r0-drc', 'r0-absolute', 'r1-drc', 'r2-drc', 'r0-eval', 'r3-eval')
for db in sys.argv[1:]:
    c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    print(db.split('/')[-2])
    for lab in LABELS:
        v = []
        for (e,) in c.execute("select episode_id from episodes where label like ? and ended=1", (f'%-{lab}%',)).fetchall():
            for gy, ey in c.execute("select gp_y, ea_y from steps where episode_id=?", (e,)):
                gap = (0.32 - gy) * 1000
                if 2 <= gap <= 10: v.append((ey - gy) * 1000)
        v.sort()
        q = lambda p: v[int(p * (len(v) - 1))] if v else float('nan')
        pos = sum(x > 3 for x in v) / max(1, len(v)); neg = sum(x < -3 for x in v) / max(1, len(v))
        print(f"  {lab:12s} steps {len(v):5d} y lead p10 {q(.1):6.1f} p50 {q(.5):6.1f} p90 {q(.9):6.1f}  >+3mm {pos:.2f}  <-3mm {neg:.2f}")
