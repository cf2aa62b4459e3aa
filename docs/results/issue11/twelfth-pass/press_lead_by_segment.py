import sqlite3, sys
# Near the board but not touching (2-10 mm): the target's lead toward the board in the corrected
# episodes of rounds 0-2 that succeeded, by segment (1 autonomous, 2 held, 3 decaying, 4 takeover).
for db in sys.argv[1:]:
    c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    print(db.split('/')[-2])
    by = {}
    for (e,) in c.execute("select episode_id from episodes where (label like '%-drc' or label like '%-absolute') and score=1").fetchall():
        for gy, ey, seg in c.execute("select gp_y, ea_y, segment from steps where episode_id=?", (e,)):
            if 2 <= (0.32 - gy) * 1000 <= 10: by.setdefault(seg, []).append((ey - gy) * 1000)
    tot = sum(len(v) for v in by.values())
    for seg, v in sorted(by.items()):
        v.sort(); q = lambda p: v[int(p * (len(v) - 1))]
        print(f"  segment {seg}: {len(v):5d} steps ({len(v)/tot:.2f})  p10 {q(.1):5.1f} p50 {q(.5):5.1f} p90 {q(.9):5.1f}  >+3mm {sum(x>3 for x in v)/len(v):.2f}")
