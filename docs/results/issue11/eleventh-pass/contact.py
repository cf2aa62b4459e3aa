import sqlite3, sys, struct
# Issue 11, eleventh pass: how far the executed target leads the gripper while the cloth presses
# on ink (wipe). For each store given (a run's drc.db) and each kind of episode: the steps whose
# gripper is within 8 mm of the board face (board_y 0.32 m) with ink in the wrist view (feature
# 5, wrist.visible), and the 10th, 50th and 90th percentiles of target z - gripper z and target
# y - gripper y (mm). A stroke up the stain shows as a large positive z lead.
# Usage: contact.py RUN/drc.db [...]
LABELS = ('demo', 'r0-drc', 'r0-absolute', 'r0-eval', 'r1-eval', 'r2-eval', 'r3-eval')
for db in sys.argv[1:]:
    c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    print(db)
    for lab in LABELS:
        eps = [r[0] for r in c.execute(
            "select episode_id from episodes where label like ? and ended=1", (f'%-{lab}%',))]
        dz, dy = [], []
        for e in eps:
            for gy, gz, ey, ez, f in c.execute(
                    "select gp_y, gp_z, ea_y, ea_z, features from steps where episode_id=?", (e,)):
                feat = struct.unpack(f'{len(f)//4}f', f)
                if 0.32 - gy < 0.008 and feat[5] > 0.5:
                    dz.append((ez - gz) * 1000); dy.append((ey - gy) * 1000)
        dz.sort(); dy.sort()
        q = lambda v, p: v[int(p * (len(v) - 1))] if v else float('nan')
        print(f"  {lab:12s} steps {len(dz):5d}  z lead p10 {q(dz,.1):5.1f} p50 {q(dz,.5):5.1f} "
              f"p90 {q(dz,.9):5.1f}  | y lead p10 {q(dy,.1):5.1f} p50 {q(dy,.5):5.1f} p90 {q(dy,.9):5.1f}")
