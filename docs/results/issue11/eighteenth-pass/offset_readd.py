#!/usr/bin/python3
"""How much of a DRC offset the policy re-adds, measured in corrected episodes' stored steps.

For every DRC-corrected episode (label *-drc) of each store, every window of 8 steps (one
action horizon) that lies wholly in one decaying segment (pedal up, offset fading) is taken:
the policy's own target (pa) moves over the window by d_pa; the applied offset at its start is
o = off * decay. The slope of d_pa on o (least squares through the origin, x/y/z pooled) is
the share of the offset the policy passes on per chunk: 0 = applied once, as the paper's law
assumes; 1 = re-added every chunk. Also prints, for the same windows, the arm's lateral move
against the policy target's: how far the arm travels from where the uncorrected policy would
have had it.

Usage: offset_readd.py STORE_DIR...
"""
import sqlite3
import sys

import numpy as np

H = 8


def windows(db):
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    eps = [r[0] for r in con.execute(
        "select episode_id from episodes where label like '%-drc'")]
    xs, ys = [], []
    for ep in eps:
        rows = con.execute(
            "select step_index, pa_x, pa_y, pa_z, off_dx, off_dy, off_dz, decay, segment, pa_missing "
            "from steps where episode_id = ? order by step_index", (ep,)).fetchall()
        i = 0
        while i + H < len(rows):
            win = rows[i:i + H + 1]
            if all(r[8] == 3 and r[9] == 0 for r in win):
                o = np.array(win[0][4:7]) * win[0][7]
                d = np.array(win[-1][1:4]) - np.array(win[0][1:4])
                if np.linalg.norm(o) > 0.002:
                    xs.append(o)
                    ys.append(d)
                i += H
            else:
                i += 1
    return np.array(xs), np.array(ys)


def main():
    for store in sys.argv[1:]:
        x, y = windows(f"{store}/drc.db")
        if len(x) == 0:
            print(f"{store}: no decaying windows")
            continue
        slope = float((x * y).sum() / (x * x).sum())
        per_axis = [float((x[:, k] * y[:, k]).sum() / (x[:, k] ** 2).sum()) for k in range(3)]
        print(f"{store}: {len(x)} windows, mean |offset| {1000 * np.linalg.norm(x, axis=1).mean():.1f} mm, "
              f"target move per offset over {H} steps {slope:+.2f} (x {per_axis[0]:+.2f}, "
              f"y {per_axis[1]:+.2f}, z {per_axis[2]:+.2f})")


if __name__ == "__main__":
    main()
