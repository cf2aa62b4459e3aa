# Issue 11, eleventh pass: whether evaluation targets leave the demonstrations' action range
# (executed action x, y, z; 2 mm margin) and how many sit within 1 mm of a z edge of it.
# Usage: clip.py RUN/drc.db [...]
import sqlite3, sys
# Are the learned policy's targets held at the edge of the demonstrations' action range?
for db in sys.argv[1:]:
    c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    dem = c.execute("select min(s.ea_x),max(s.ea_x),min(s.ea_y),max(s.ea_y),min(s.ea_z),max(s.ea_z) from steps s join episodes e using(episode_id) where e.label like '%-demo%'").fetchone()
    print(db.split('/')[-2], 'demo action range x [%.3f %.3f] y [%.3f %.3f] z [%.3f %.3f]' % dem)
    for lab in ('r0-eval', 'r3-eval', 'r0-drc', 'r0-absolute'):
        rows = c.execute("select s.ea_x, s.ea_y, s.ea_z from steps s join episodes e using(episode_id) where e.label like ?", (f'%-{lab}%',)).fetchall()
        n = len(rows)
        def frac(i, lo, hi):
            return sum(1 for r in rows if r[i] > hi + 0.002 or r[i] < lo - 0.002) / n
        edge = sum(1 for r in rows if abs(r[2]-dem[5]) < 0.001 or abs(r[2]-dem[4]) < 0.001) / n
        print(f"   {lab:12s} n {n:6d} outside demo range (2 mm): x {frac(0,dem[0],dem[1]):.3f} y {frac(1,dem[2],dem[3]):.3f} z {frac(2,dem[4],dem[5]):.3f}; within 1 mm of a z edge {edge:.3f}")
