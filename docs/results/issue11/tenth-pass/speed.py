import sqlite3, sys, math, collections
# Issue 11, tenth pass: how fast the executed target moves, per kind of episode, pooled over the
# stores given (each run's drc.db). Per label group (task prefix and object dropped): episodes,
# full successes, timeouts, mean steps per episode, the executed target's mean horizontal motion
# per 0.1 s step (mm), and the share of steps that move it less than 1 mm.
# Usage: speed.py RUN/drc.db [...]
groups = collections.defaultdict(lambda: [0, 0, 0.0, 0, 0, 0])  # eps, steps, path, slow, timeouts(failure), successes
for db in sys.argv[1:]:
    c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    eps = c.execute("select episode_id, label, score, failure from episodes where ended=1").fetchall()
    for eid, label, score, failure in eps:
        key = label.split('-', 1)[1]
        for suffix in ('-stain', '-raspberry'):
            key = key.replace(suffix, '')
        rows = c.execute("select ea_x, ea_y, ea_z from steps where episode_id=? order by step_index", (eid,)).fetchall()
        g = groups[key]
        g[0] += 1; g[1] += len(rows)
        for a, b in zip(rows, rows[1:]):
            d = math.hypot(b[0]-a[0], b[1]-a[1]) * 1000
            g[2] += d
            g[3] += d < 1.0
        g[4] += (failure == 'timeout')
        g[5] += (score >= 1.0)
print(f"{'label':22s} {'eps':>4s} {'succ':>4s} {'tmo':>4s} {'steps/ep':>8s} {'mm/step':>8s} {'<1mm %':>7s}")
for k in sorted(groups):
    e, s, p, slow, t, ok = groups[k]
    print(f"{k:22s} {e:4d} {ok:4d} {t:4d} {s/e:8.1f} {p/max(1,s-e):8.2f} {100*slow/max(1,s-e):7.1f}")
