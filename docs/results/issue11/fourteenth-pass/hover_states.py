import sqlite3, struct, sys
import numpy as np
# Issue 11, fourteenth pass: are the states where round 3's wipe policy fails to press covered by
# what it was taught? For the steps 2-10 mm in front of the board (y = 0.32 m):
#   taught: every demonstration step and the takeover steps (segment 4) of the absolute episodes
#           of rounds 0-2 (what `--corrections absolute` trains on); a taught press leads the
#           gripper toward the board by more than 3 mm;
#   round 3: the steps of round 3's evaluation episodes, split by the episode's outcome.
# An observation is the 20 image features, the gripper position and opening (the policy's
# current frame without its rotation), each dimension scaled by the taught steps' standard
# deviation. Printed: the median distance from each step to the nearest taught step and to the
# nearest taught press, and, as the scale, the same for the taught presses to those of the
# other episodes (leave one episode out); the mean share of presses among each step's 10
# nearest taught steps (what the data says to do there), and the median of those neighbours'
# mean lead beside the median lead of the policy's own target at the step.
# Usage: hover_states.py RUN/drc.db [...]


def near_board(c, where, args):
    rows = c.execute(
        f"select s.episode_id, s.features, s.gp_x, s.gp_y, s.gp_z, s.gp_open, s.ea_y, s.segment "
        f"from steps s join episodes e using (episode_id) where {where}", args).fetchall()
    out = []
    for ep, f, gx, gy, gz, go, ey, seg in rows:
        if 2 <= (0.32 - gy) * 1000 <= 10:
            lead = (ey - gy) * 1000
            out.append((ep, list(struct.unpack(f'{len(f) // 4}f', f)) + [gx, gy, gz, go],
                        lead > 3, seg, lead))
    return out


def distances(queries, refs, ref_eps=None, query_eps=None):
    d = np.sqrt(((queries[:, None, :] - refs[None, :, :]) ** 2).sum(-1))
    if ref_eps is not None:
        d[query_eps[:, None] == ref_eps[None, :]] = np.inf
    return d


def nearest(queries, refs, ref_eps=None, query_eps=None):
    return distances(queries, refs, ref_eps, query_eps).min(1)


def neighbours(queries, refs, values, k=10):
    """Each query's mean of `values` over its k nearest taught steps."""
    idx = np.argsort(distances(queries, refs), axis=1)[:, :k]
    return values[idx].mean(1)


for db in sys.argv[1:]:
    c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    taught = near_board(c, "e.label like '%-demo'", ())
    taught += [t for t in near_board(c, "e.label like '%-r_-absolute' and s.segment = 4", ())]
    obs = np.array([t[1] for t in taught])
    scale = obs.std(0)
    scale[scale < 1e-9] = 1.0
    obs /= scale
    press = np.array([t[2] for t in taught])
    lead = np.array([t[4] for t in taught])
    eps = np.array([t[0] for t in taught])
    base = nearest(obs[press], obs[press], eps[press], eps[press])
    parts = [f"taught {len(taught)} steps, {press.sum()} presses; press to press of another episode {np.median(base):.2f}"]
    for name, cond in (("round-3 successes", "= 1"), ("round-3 failures", "< 1")):
        q = near_board(c, f"e.label like '%-r3-eval%' and e.score {cond}", ())
        if not q:
            continue
        qo = np.array([t[1] for t in q]) / scale
        parts.append(f"{name} {len(q)} steps ({sum(t[2] for t in q) / len(q):.2f} press): to the nearest taught step "
                     f"{np.median(nearest(qo, obs)):.2f}, to the nearest taught press {np.median(nearest(qo, obs[press])):.2f}, "
                     f"presses among the 10 nearest taught steps {neighbours(qo, obs, press).mean():.2f}, "
                     f"their mean lead {np.median(neighbours(qo, obs, lead)):+.1f} mm against the policy's own "
                     f"{np.median([t[4] for t in q]):+.1f} mm (medians)")
    print(f"{db.split('/')[-1]}: " + "; ".join(parts))
