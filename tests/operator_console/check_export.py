#!/usr/bin/env python3
"""Checks a drc robomimic export against the SQLite store it came from (console_e2e_test).

usage: check_export.py EXPORT.hdf5 STORE.sqlite [--images]

Every ended episode with steps must be one demo; per demo the step count, executed actions,
policy actions, offsets, decay factors, pedal and segments must equal what SQL reads from the
store, and with --images every camera's frames must be there at the stored size. Prints one
line per failure and exits 1 if there is any.
"""
import json
import sqlite3
import sys

import h5py
import numpy as np


def rotvec(q):
    """Rotation vectors of unit quaternions [n, 4] (w, x, y, z), w made non-negative."""
    q = np.where(q[:, :1] < 0, -q, q)
    v = q[:, 1:]
    s = np.linalg.norm(v, axis=1)
    angle = 2.0 * np.arctan2(s, q[:, 0])
    scale = np.where(s > 1e-12, angle / np.maximum(s, 1e-300), 2.0)
    return v * scale[:, None]


def main():
    export_path, db_path = sys.argv[1], sys.argv[2]
    images = "--images" in sys.argv[3:]
    failures = []
    db = sqlite3.connect(f"file:{db_path}?mode=ro", uri=True)
    stored = {row[0] for row in db.execute(
        "SELECT e.episode_id FROM episodes e WHERE e.ended = 1 AND EXISTS "
        "(SELECT 1 FROM steps s WHERE s.episode_id = e.episode_id)")}
    with h5py.File(export_path, "r") as f:
        data = f["data"]
        env = json.loads(data.attrs["env_args"])
        if "action_layout" not in env["env_kwargs"]:
            failures.append("env_args has no action_layout")
        if not env["env_kwargs"].get("control_period_s", 0) > 0:
            failures.append(f"env_args has no control period: {env['env_kwargs']}")
        exported = {}
        total = 0
        for name, demo in data.items():
            exported[demo.attrs["episode_id"]] = demo
            total += int(demo.attrs["num_samples"])
        if set(exported) != stored:
            failures.append(f"episodes: exported {sorted(exported)} != stored {sorted(stored)}")
        if int(data.attrs["total"]) != total:
            failures.append(f"data.attrs['total'] {data.attrs['total']} != {total}")
        for episode_id, demo in exported.items():
            rows = np.array(db.execute(
                "SELECT step_index, ea_x, ea_y, ea_z, ea_qw, ea_qx, ea_qy, ea_qz, ea_open, "
                "pa_x, pa_y, pa_z, pa_qw, pa_qx, pa_qy, pa_qz, pa_open, "
                "off_dx, off_dy, off_dz, off_rx, off_ry, off_rz, decay, pedal, segment, pa_missing "
                "FROM steps WHERE episode_id = ? ORDER BY step_index", (episode_id,)).fetchall(),
                dtype=np.float64)
            n = len(rows)
            where = f"{episode_id}:"
            if int(demo.attrs["num_samples"]) != n or demo["actions"].shape != (n, 7):
                failures.append(f"{where} {demo['actions'].shape} steps exported, {n} stored")
                continue
            for key, cols in (("actions", slice(1, 9)), ("drc/policy_action", slice(9, 17))):
                want = np.concatenate([rows[:, cols][:, :3], rotvec(rows[:, cols][:, 3:7]),
                                       rows[:, cols][:, 7:8]], axis=1)
                if not np.allclose(demo[key][()], want, atol=1e-9, rtol=0):
                    failures.append(f"{where} {key} differ from the store")
            checks = (("drc/offset", rows[:, 17:23]), ("drc/decay_factor", rows[:, 23]),
                      ("drc/pedal_held", rows[:, 24]), ("drc/segment", rows[:, 25]),
                      ("drc/policy_action_missing", rows[:, 26]), ("drc/step_index", rows[:, 0]))
            for key, want in checks:
                if not np.array_equal(demo[key][()].astype(np.float64), want):
                    failures.append(f"{where} {key} differ from the store")
            stamps = demo["drc/stamp_ns"][()]
            if n >= 2 and not np.isclose(demo.attrs["control_period_s"],
                                         np.median(np.diff(stamps)) * 1e-9, rtol=0.5):
                failures.append(f"{where} control_period_s {demo.attrs['control_period_s']} is "
                                f"not the stamps' step interval")
            dones = demo["dones"][()]
            if dones[-1] != 1 or dones[:-1].any():
                failures.append(f"{where} dones is not 1 on the last step only")
            if demo["obs/drc_frame"].shape[0] != n:
                failures.append(f"{where} obs/drc_frame has {demo['obs/drc_frame'].shape[0]} rows")
            if images:
                cameras = db.execute(
                    "SELECT camera, width_px, height_px, COUNT(*) FROM step_frames "
                    "WHERE episode_id = ? GROUP BY camera", (episode_id,)).fetchall()
                if not cameras:
                    failures.append(f"{where} the store has no frames to compare")
                for camera, width, height, count in cameras:
                    key = f"obs/{camera}_image"
                    if key not in demo:
                        failures.append(f"{where} {key} missing")
                    elif demo[key].shape != (n, height, width, 3) or count != n:
                        failures.append(f"{where} {key} is {demo[key].shape}, store has {count} "
                                        f"frames of {width}x{height}")
                    elif demo[key].dtype != np.uint8 or demo[key][()].max() == 0:
                        failures.append(f"{where} {key} is not a uint8 image")
    for failure in failures:
        print(failure)
    print(f"checked {len(exported)} episodes, {total} steps: {len(failures)} failures")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
