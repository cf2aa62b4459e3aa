import sqlite3, sys, math
# The policy's own steps right before each press (the "lead-in" the operator stepped in to stop),
# in the successful corrected episodes of rounds 0-2. Segments: 1 autonomous, 2 held, 3 decaying,
# 4 takeover. Wipe's board face is at y = 0.32 m; "near" = 2-10 mm from it, "press" = the target
# leads the gripper toward the board by more than 3 mm.
WINDOWS = (10, 20, 30, 50, 90)
def q(v, p): return v[int(p * (len(v) - 1))] if v else float('nan')
for db in sys.argv[1:]:
    c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    wipe = 'wipe' in db
    runs, still_runs = [], []
    auto_steps = 0
    in_window = {w: 0 for w in WINDOWS}
    near = {w: [0, 0] for w in WINDOWS}   # near-board autonomous steps inside the window: count, presses
    near_out = {w: [0, 0] for w in WINDOWS}
    for (e,) in c.execute("select episode_id from episodes where (label like '%-drc' or label like '%-absolute') and score=1"):
        rows = c.execute("select segment, gp_x, gp_y, gp_z, ea_y from steps where episode_id=? order by step_index", (e,)).fetchall()
        seg = [r[0] for r in rows]
        pressed = lambda s: s in (2, 4)
        dist_to_press = [None] * len(rows)
        nxt = None
        for t in range(len(rows) - 1, -1, -1):
            if pressed(seg[t]): nxt = t
            dist_to_press[t] = None if nxt is None else nxt - t
        for t in range(len(rows)):
            if pressed(seg[t]) and (t == 0 or not pressed(seg[t - 1])):
                u = t - 1; n = 0; still = 0
                while u >= 0 and seg[u] == 1:
                    n += 1
                    if u > 0 and math.dist(rows[u][1:4], rows[u - 1][1:4]) < 1e-3: still += 1
                    u -= 1
                runs.append(n); still_runs.append(still)
            if seg[t] != 1: continue
            auto_steps += 1
            d = dist_to_press[t]
            is_near = wipe and 2 <= (0.32 - rows[t][2]) * 1000 <= 10
            presses = (rows[t][4] - rows[t][2]) * 1000 > 3
            for w in WINDOWS:
                inside = d is not None and 0 < d <= w
                in_window[w] += inside
                if is_near:
                    bucket = near if inside else near_out
                    bucket[w][0] += 1; bucket[w][1] += presses
    runs.sort(); still_runs.sort()
    print(db.split('/')[-2])
    print(f"  presses {len(runs)}; autonomous steps before each: p10 {q(runs,.1)} p50 {q(runs,.5)} p90 {q(runs,.9)};"
          f" of them still (< 1 mm per step): p50 {q(still_runs,.5)} p90 {q(still_runs,.9)}")
    for w in WINDOWS:
        line = f"  window {w:3d} steps: {in_window[w] / max(auto_steps, 1):.2f} of {auto_steps} autonomous steps"
        if wipe:
            a, b = near[w], near_out[w]
            line += (f"; near the board inside {a[0]} (press {a[1] / max(a[0], 1):.2f}),"
                     f" outside {b[0]} (press {b[1] / max(b[0], 1):.2f})")
        print(line)
