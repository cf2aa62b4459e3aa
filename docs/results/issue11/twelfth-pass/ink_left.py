import sqlite3, struct, subprocess, sys
# Issue 11, twelfth pass: for each wipe evaluation episode of rounds 0 and 3 that did not fully
# succeed, the ink left at the end and the step of the first erasure (replayed with
# drc-sim-replay --steps), and the share of the last 50 steps in which the top and the wrist
# camera saw a blob (features 0 and 5).
# Usage: ink_left.py RUN/drc.db [...]   (DRC_SIM_REPLAY: the replay binary)
import os
R = os.environ.get('DRC_SIM_REPLAY', '/tmp/runbin18/arm_agent/sim/drc-sim-replay')
for db in sys.argv[1:]:
    c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    for lab in ('r0-eval', 'r3-eval'):
        for (e,) in c.execute("select episode_id from episodes where label like ? and ended=1 and score<1", (f'%-{lab}%',)).fetchall():
            out = subprocess.run([R, '--db', db, '--episode', e, '--steps'], capture_output=True, text=True).stdout
            left = tot = None; first = None
            for line in out.splitlines():
                f = line.split()
                if len(f) > 8 and f[0] == 'step':
                    left, tot = int(f[6]), int(f[8])
                    if first is None and left < tot: first = int(f[1])
            rows = c.execute("select features from steps where episode_id=? order by step_index desc limit 50", (e,)).fetchall()
            feats = [struct.unpack(f'{len(r[0])//4}f', r[0]) for r in rows]
            wv = sum(ft[5] > 0.5 for ft in feats) / max(1, len(feats))
            tv = sum(ft[0] > 0.5 for ft in feats) / max(1, len(feats))
            print(f"{db.split('/')[-2]} {lab} first_erase {first if first is not None else '-'} left {left} of {tot} top_visible_last50 {tv:.2f} wrist_visible_last50 {wv:.2f}")
